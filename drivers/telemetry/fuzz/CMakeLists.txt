# libFuzzer target for the telemetry datagram and the monitor's JSON of it (EMA_BUILD_FUZZERS=ON,
# cmake/Fuzzers.cmake; scripts/fuzz.sh runs it), seeded with corpus/: valid datagrams (gen_corpus.py).
# firmware/supervisor.cpp: describe_faults, the fault names in the JSON (it depends on nothing else);
# udp/datagram_key.cpp: the position codec's MAC (libsodium, not instrumented).
ema_add_fuzzer(fuzz_telemetry_datagram
               SOURCES fuzz_telemetry_datagram.cpp ../telemetry_datagram.cpp ../../udp/position_datagram.cpp
                       ../../udp/datagram_key.cpp ../../../tools/monitor/datagram_json.cpp
                       ../../../firmware/supervisor.cpp
               CORPUS corpus MAX_LEN 1024 LIBS PkgConfig::SODIUM)
