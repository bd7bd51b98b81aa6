# libFuzzer target for the evdev event decoder (EMA_BUILD_FUZZERS=ON, cmake/Fuzzers.cmake; scripts/fuzz.sh
# runs it), seeded with corpus/ (make_corpus.py). 1024 bytes: the 36-byte calibration and 41 events of 24
# bytes (struct input_event on a 64-bit host).
ema_add_fuzzer(fuzz_input_events SOURCES fuzz_input_events.cpp ../event_decoder.cpp ../joystick_config.cpp
               CORPUS corpus MAX_LEN 1024 LIBS ema_hal)
