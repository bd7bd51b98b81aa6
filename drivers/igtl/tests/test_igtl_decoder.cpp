// The decoding boundary against messages packed by Debian's OpenIGTLink library (the sender's side of
// the same protocol): what it accepts, and each rejection by name.
#include "drivers/igtl/frame_transform.hpp"
#include "drivers/igtl/igtl_decoder.hpp"
#include "drivers/igtl/igtl_publisher.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <string>

namespace ema::drivers::igtl {
namespace {

std::span<const std::uint8_t> bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

Eigen::Matrix4d pose_at(double x, double y, double z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  // A rotation of 30 degrees about z: the position must not depend on the orientation.
  m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  m.topRightCorner<3, 1>() = Eigen::Vector3d(x, y, z);
  return m;
}

/// Writes a big-endian uint64 into the header at byte offset at.
void put_u64(std::string& msg, std::size_t at, std::uint64_t v) {
  for (int i = 7; i >= 0; --i) {
    msg[at + static_cast<std::size_t>(i)] = static_cast<char>(v & 0xFF);
    v >>= 8;
  }
}

TEST(IgtlDecoder, ATransformGivesItsTranslationAndTimestamp) {
  IgtlDecoder d({MessageKind::kTransform, "Tracker", ""});
  // 1.5 s and 250 ms after an epoch: the fraction 0.25 * 2^32 is exact, so the nanoseconds come back exact.
  const std::int64_t t_ns = 1'500'000'000 + 250'000'000;
  const DecodedMessage m = d.decode(bytes(pack_message(MessageKind::kTransform, "Tracker", "", pose_at(12.5, -3.25, 40), t_ns)));
  ASSERT_TRUE(m.ok()) << to_string(m.error);
  // Float32 on the wire: 12.5, -3.25 and 40 are exact in binary.
  EXPECT_EQ(m.pose.position, Eigen::Vector3d(12.5, -3.25, 40));
  EXPECT_EQ(m.pose.timestamp_ns, t_ns);
}

TEST(IgtlDecoder, APositionAndATrackingDataElementDecodeToo) {
  IgtlDecoder p({MessageKind::kPosition, "", ""});
  const DecodedMessage a = p.decode(bytes(pack_message(MessageKind::kPosition, "Probe", "", pose_at(1, 2, 3), 0)));
  ASSERT_TRUE(a.ok()) << to_string(a.error);
  EXPECT_EQ(a.pose.position, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(a.pose.timestamp, 0U);  // 0: the sender gave none
  IgtlDecoder t({MessageKind::kTrackingData, "", "Robot"});
  const DecodedMessage b = t.decode(bytes(pack_message(MessageKind::kTrackingData, "Tracker", "Robot", pose_at(4, 5, 6), 0)));
  ASSERT_TRUE(b.ok()) << to_string(b.error);
  EXPECT_EQ(b.pose.position, Eigen::Vector3d(4, 5, 6));
}

TEST(IgtlDecoder, TheFractionOfASecondRoundsToTheNearestNanosecond) {
  // 2^31 / 2^32 s = 0.5 s exactly; 1 / 2^32 s = 0.2328 ns rounds to 0.
  EXPECT_EQ(timestamp_to_ns((7ULL << 32) | (1ULL << 31)), 7'500'000'000);
  EXPECT_EQ(timestamp_to_ns(1ULL), 0);
  // 3 / 2^32 s = 0.698 ns rounds to 1.
  EXPECT_EQ(timestamp_to_ns(3ULL), 1);
}

TEST(IgtlDecoder, WrongTypeDeviceAndElementAreRejectedByName) {
  const std::string tdata = pack_message(MessageKind::kTrackingData, "Tracker", "Needle", pose_at(0, 0, 0), 0);
  EXPECT_EQ(IgtlDecoder({MessageKind::kTransform, "", ""}).decode(bytes(tdata)).error, IgtlError::kWrongType);
  EXPECT_EQ(IgtlDecoder({MessageKind::kTrackingData, "Other", ""}).decode(bytes(tdata)).error, IgtlError::kWrongDevice);
  EXPECT_EQ(IgtlDecoder({MessageKind::kTrackingData, "", "Robot"}).decode(bytes(tdata)).error, IgtlError::kNoElement);
}

TEST(IgtlDecoder, ABodySizeThatDisagreesIsRejected) {
  IgtlDecoder d({MessageKind::kTransform, "", ""});
  std::string msg = pack_message(MessageKind::kTransform, "Tracker", "", pose_at(1, 2, 3), 0);
  // The buffer one byte short of what the header declares.
  EXPECT_EQ(d.decode(bytes(msg.substr(0, msg.size() - 1))).error, IgtlError::kWrongBodySize);
  // The header declares 47 bytes (TRANSFORM's body is 48) and the buffer carries 47.
  std::string shorter = msg.substr(0, msg.size() - 1);
  put_u64(shorter, 42, 47);
  EXPECT_EQ(d.decode(bytes(shorter)).error, IgtlError::kWrongBodySize);
  // 2^40 bytes declared: beyond kMaxBodyBytes, the connection must close.
  put_u64(msg, 42, 1ULL << 40);
  EXPECT_EQ(d.decode(bytes(msg)).error, IgtlError::kTooLarge);
}

TEST(IgtlDecoder, ACorruptedBodyFailsTheLibrarysCrc) {
  IgtlDecoder d({MessageKind::kTransform, "", ""});
  std::string msg = pack_message(MessageKind::kTransform, "Tracker", "", pose_at(1, 2, 3), 0);
  msg[kHeaderBytes + 5] = static_cast<char>(msg[kHeaderBytes + 5] ^ 0x10);
  EXPECT_EQ(d.decode(bytes(msg)).error, IgtlError::kWrongCrc);
}

TEST(IgtlDecoder, AnotherHeaderVersionIsRejected) {
  IgtlDecoder d({MessageKind::kTransform, "", ""});
  std::string msg = pack_message(MessageKind::kTransform, "Tracker", "", pose_at(1, 2, 3), 0);
  msg[1] = 2;  // header version 2 (OpenIGTLink 3's extended header)
  EXPECT_EQ(d.decode(bytes(msg)).error, IgtlError::kWrongVersion);
}

TEST(IgtlDecoder, AScaledOrReflectedRotationIsNotRigid) {
  IgtlDecoder d({MessageKind::kTransform, "", ""});
  Eigen::Matrix4d scaled = pose_at(1, 2, 3);
  scaled.topLeftCorner<3, 3>() *= 1.01;  // R^T R = 1.0201 I: 2e-2 off, beyond 1e-3
  EXPECT_EQ(d.decode(bytes(pack_message(MessageKind::kTransform, "T", "", scaled, 0))).error, IgtlError::kNonRigid);
  Eigen::Matrix4d mirrored = Eigen::Matrix4d::Identity();
  mirrored(2, 2) = -1.0;  // orthonormal, determinant -1
  EXPECT_EQ(d.decode(bytes(pack_message(MessageKind::kTransform, "T", "", mirrored, 0))).error, IgtlError::kNonRigid);
}

TEST(IgtlDecoder, ANonFinitePoseIsReportedWithANanPosition) {
  IgtlDecoder d({MessageKind::kTransform, "", ""});
  const DecodedMessage m = d.decode(bytes(pack_message(
      MessageKind::kTransform, "T", "", pose_at(std::numeric_limits<double>::quiet_NaN(), 0, 0), 0)));
  EXPECT_EQ(m.error, IgtlError::kNonFinite);
  EXPECT_TRUE(std::isnan(m.pose.position.x()));
}

TEST(FrameTransform, AConfiguredTransformMustBeRigid) {
  FrameTransform f;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 3) = 0.1;
  ASSERT_FALSE(make_frame_transform(m, 1e-3, f));
  // 20 mm along x in the tracker, then the 0.1 m offset: 0.12 m.
  EXPECT_DOUBLE_EQ(f.apply(Eigen::Vector3d(20, 0, 0)).x(), 0.12);
  Eigen::Matrix4d sheared = m;
  sheared(0, 1) = 0.01;
  const auto e1 = make_frame_transform(sheared, 1e-3, f);
  ASSERT_TRUE(e1);
  EXPECT_NE(e1->find("not orthonormal"), std::string::npos) << *e1;
  Eigen::Matrix4d bottom = m;
  bottom(3, 0) = 1.0;
  const auto e2 = make_frame_transform(bottom, 1e-3, f);
  ASSERT_TRUE(e2);
  EXPECT_NE(e2->find("last row"), std::string::npos) << *e2;
  Eigen::Matrix4d mirror = m;
  mirror(1, 1) = -1.0;
  const auto e3 = make_frame_transform(mirror, 1e-3, f);
  ASSERT_TRUE(e3);
  EXPECT_NE(e3->find("reflection"), std::string::npos) << *e3;
  Eigen::Matrix4d nan = m;
  nan(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(make_frame_transform(nan, 1e-3, f));
}

}  // namespace
}  // namespace ema::drivers::igtl
