// Writes the supervisor's fault bits as JSON for the HIL checkers (tests/hil/hilcheck/fault_bits.py):
//
//   {"fault_bits": {"non-finite-output": 1, "driver-heartbeat": 2, ...}}
//
// Each name is the one describe_faults() gives the bit, which is what the controller's summary prints, so
// the checkers know the bits and their names from the firmware itself rather than from a copy. A bit is
// listed when describe_faults() has a name for it.
//
//   ema-hil-fault-bits OUT.json
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "firmware/supervisor.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT.json\n", argv[0]);
    return 2;
  }
  std::FILE* out = std::fopen(argv[1], "w");
  if (out == nullptr) {
    std::perror(argv[1]);
    return 1;
  }
  std::fprintf(out, "{\"fault_bits\": {");
  const char* sep = "";
  for (unsigned i = 0; i < 32; ++i) {
    const std::uint32_t bit = std::uint32_t{1} << i;
    char name[128];
    ema::firmware::describe_faults(bit, name, sizeof name);
    if (std::strcmp(name, "none") == 0) continue;
    std::fprintf(out, "%s\n  \"%s\": %lu", sep, name, static_cast<unsigned long>(bit));
    sep = ",";
  }
  std::fprintf(out, "\n}}\n");
  return std::fclose(out) == 0 ? 0 : 1;
}
