// Writes the fuzzer's seed corpus (corpus/): valid messages packed by Debian's OpenIGTLink library, each
// prefixed by the byte that selects the decoder's configured type (0 TRANSFORM, 1 POSITION, 2 TDATA) and
// suffixed by a byte whose low three bits are non-zero (the harness then fixes up the CRC).
//   c++ -std=c++20 -I. -I/usr/include/eigen3 -I/usr/include/openigtlink drivers/igtl/fuzz/make_corpus.cpp \
//       drivers/igtl/igtl_publisher.cpp drivers/igtl/igtl_link.cpp drivers/igtl/igtl_decoder.cpp -lOpenIGTLink -o make_corpus && ./make_corpus DIR
#include "drivers/igtl/igtl_publisher.hpp"

#include <Eigen/Geometry>

#include <fstream>
#include <string>

using namespace ema::drivers::igtl;

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "drivers/igtl/fuzz/corpus";
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  pose.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  pose.topRightCorner<3, 1>() = Eigen::Vector3d(12.5, -7.25, 40.0);
  const std::int64_t stamp = 1'700'000'000'123'456'789;
  const struct {
    const char* name;
    MessageKind kind;
    const char* device;
    const char* element;
    std::int64_t stamp;
  } seeds[] = {
      {"transform", MessageKind::kTransform, "Tracker", "", stamp},
      {"transform_untimed", MessageKind::kTransform, "Other", "", 0},
      {"position", MessageKind::kPosition, "Tracker", "", stamp},
      {"tdata", MessageKind::kTrackingData, "Tracker", "Robot", stamp},
      {"tdata_other_element", MessageKind::kTrackingData, "Tracker", "Needle", 0},
  };
  for (const auto& s : seeds) {
    std::ofstream f(dir + "/" + s.name, std::ios::binary);
    f.put(static_cast<char>(s.kind));
    f << pack_message(s.kind, s.device, s.element, pose, s.stamp);
    f.put('\x01');
  }
  return 0;
}
