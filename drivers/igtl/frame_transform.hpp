// The tracker-to-coil-frame transform of the OpenIGTLink source: a configured 4x4 homogeneous matrix,
// validated as rigid, and the unit scale of the tracker's positions (OpenIGTLink streams millimetres).
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>

namespace ema::drivers::igtl {

/// A validated rigid transform: p_coil [m] = R * (scale_m_per_unit * p_tracker) + t.
struct FrameTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();  ///< [m] the tracker origin in the coil frame
  double scale_m_per_unit = 1e-3;                           ///< [m per tracker unit] 1e-3 for millimetres

  /// [m] A tracker position in the coil frame.
  Eigen::Vector3d apply(const Eigen::Vector3d& p_tracker) const {
    return rotation * (scale_m_per_unit * p_tracker) + translation_m;
  }
};

/// Largest deviation from a rigid transform accepted in the configuration (the matrix is written by
/// hand or pasted from a calibration with a few digits): |R^T R - I| entries and |det R - 1|.
inline constexpr double kConfigRigidTolerance = 1e-4;

/// Checks a 4x4 (translation in metres) and builds the transform; the error names the defect: a
/// non-finite entry, a last row other than 0 0 0 1, a rotation that is not orthonormal (the largest
/// deviation), a reflection (determinant -1).
std::optional<std::string> make_frame_transform(const Eigen::Matrix4d& m, double scale_m_per_unit, FrameTransform& out);

}  // namespace ema::drivers::igtl
