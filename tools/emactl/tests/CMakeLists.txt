# tools/emactl/ unit tests: the fit, the step response, the wiring diagnosis, the bus view, in process.
ema_add_gtest(emactl_test SOURCES test_actuation_fit.cpp test_step_response.cpp test_wiring.cpp test_bus_view.cpp
              LIBS ema_emactl)
