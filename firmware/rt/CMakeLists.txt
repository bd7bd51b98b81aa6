# firmware/rt/: the fixed-rate real-time runner, lock-free telemetry, real-time setup.
