# sim_hal/bench/: the emulated bench on a real CAN interface: driver nodes, field stage, plant, tracker.
