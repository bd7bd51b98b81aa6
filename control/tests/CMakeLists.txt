# control/ unit tests: one behaviour per test, expected values derived in comments.
ema_add_gtest(ema_control_tests
  SOURCES test_plant.cpp test_tuning.cpp test_gradient_cap.cpp test_reference_shaper.cpp
          test_allocation.cpp test_glc.cpp test_control_no_alloc.cpp test_pid_gains.cpp test_pid_limits.cpp
          test_authority_ok.cpp
          test_reachable_gradient.cpp test_vector_drag.cpp test_flow_profile.cpp
  LIBS ema_control)
# The PID baseline's step allocates nothing: its own program, since the counting operator new
# (tests/support/counting_new.hpp) may be defined once per executable.
ema_add_gtest(ema_pid_noalloc_tests SOURCES test_pid_no_alloc.cpp LIBS ema_control)
