// ema-can-link: prints the SocketCAN settings of a controller configuration's [can] section, one
// key=value per line (firmware/can/link_setup.hpp), for the boot-time link bring-up
// (packaging/can-link/ema-can-link-up). The values come from the controller's own reader, so the link and
// the controller can never disagree.
//
//   ema-can-link FILE
//
// Exit status: 0 printed, 2 usage error, 3 configuration refused (the message names file, key, value
// and what is allowed), 4 the configuration has no CAN link (hal.kind is not "can").
#include "firmware/can/link_setup.hpp"
#include "firmware/config/config.hpp"

#include <cstdio>
#include <cstring>
#include <optional>
#include <string>

int main(int argc, char** argv) {
  if (argc != 2 || std::strcmp(argv[1], "--help") == 0) {
    std::fprintf(argc == 2 ? stdout : stderr,
                 "usage: ema-can-link FILE\nprints the SocketCAN settings (interface, bitrate, fd, dbitrate, "
                 "restart_ms, txqueuelen) of the controller configuration FILE\n");
    return argc == 2 ? 0 : 2;
  }
  using ema::firmware::Section;
  using ema::firmware::SectionReader;
  // [sim] and [bench] belong to the simulation and the emulated bench; ema-controller reads them itself.
  const auto ignore = [](std::optional<Section>, const ema::firmware::ControllerConfig&) {};
  try {
    const auto cfg = ema::firmware::load_config(argv[1], {}, {SectionReader{"sim", ignore}, SectionReader{"bench", ignore}});
    if (cfg.hal != ema::firmware::HalKind::kCan) {
      std::fprintf(stderr, "ema-can-link: %s: hal.kind is not \"can\": no CAN link to bring up\n", argv[1]);
      return 4;
    }
    std::fputs(ema::firmware::can::format_link_setup(ema::firmware::can::link_setup(cfg.can.link)).c_str(), stdout);
    return 0;
  } catch (const ema::firmware::ConfigError& e) {
    std::fprintf(stderr, "ema-can-link: configuration refused: %s\n", e.what());
    return 3;
  }
}
