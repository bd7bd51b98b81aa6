#include "drivers/igtl/frame_transform.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>

namespace ema::drivers::igtl {

std::optional<std::string> make_frame_transform(const Eigen::Matrix4d& m, double scale_m_per_unit, FrameTransform& out) {
  char buf[160];
  if (!m.allFinite()) return std::string("has a non-finite entry");
  if (m(3, 0) != 0.0 || m(3, 1) != 0.0 || m(3, 2) != 0.0 || m(3, 3) != 1.0) {
    std::snprintf(buf, sizeof buf, "last row is [%g, %g, %g, %g]: a homogeneous transform's is [0, 0, 0, 1]",
                  m(3, 0), m(3, 1), m(3, 2), m(3, 3));
    return std::string(buf);
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double dev = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (dev > kConfigRigidTolerance) {
    std::snprintf(buf, sizeof buf,
                  "rotation is not orthonormal: largest entry of R^T R - I is %.3g, allowed %.0e (a scale or "
                  "shear is not rigid)", dev, kConfigRigidTolerance);
    return std::string(buf);
  }
  const double det = r.determinant();
  if (std::abs(det - 1.0) > kConfigRigidTolerance) {
    std::snprintf(buf, sizeof buf, "rotation has determinant %.6g: a reflection, not a rigid transform", det);
    return std::string(buf);
  }
  if (!(scale_m_per_unit > 0.0) || !std::isfinite(scale_m_per_unit)) return std::string("unit scale must be positive");
  out.rotation = r;
  out.translation_m = m.topRightCorner<3, 1>();
  out.scale_m_per_unit = scale_m_per_unit;
  return std::nullopt;
}

}  // namespace ema::drivers::igtl
