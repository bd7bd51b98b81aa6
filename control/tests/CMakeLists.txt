# control/ unit tests: one behaviour per test, expected values derived in comments.
ema_add_gtest(ema_control_tests
  SOURCES test_plant.cpp test_tuning.cpp test_gradient_cap.cpp test_reference_shaper.cpp
          test_allocation.cpp test_glc.cpp test_control_no_alloc.cpp
  LIBS ema_control)
