// Value types shared by the control library, the HAL interfaces and the loop.
//
// Every vector is fixed-size (or dynamic with a compile-time maximum), so nothing here touches the heap.
#pragma once

#include <Eigen/Core>

#include <cstdint>

namespace ema::control {

/// Largest number of controlled axes (x, y, z).
inline constexpr int kMaxAxes = 3;
/// Largest number of coils the firmware drives.
inline constexpr int kMaxCoils = 16;

/// One value per axis. Entries beyond the configured axis count are kept at zero.
using AxisVector = Eigen::Matrix<double, kMaxAxes, 1>;

/// One value per coil; sized once at configuration time, storage is inline (never heap).
using CoilVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxCoils, 1>;

/// Gradient per ampere [T/m/A]: rows are axes, columns are coils. Inline storage.
using ActuationMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxAxes, kMaxCoils>;

/// Pseudo-inverse of an ActuationMatrix [A per T/m]: rows are coils, columns are axes.
using AllocationMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxCoils, kMaxAxes>;

/// A position estimate from the imaging/tracking computer.
struct PositionMeasurement {
  std::int64_t timestamp_ns = 0;  ///< [ns] instant the image was taken, on the controller's clock
  AxisVector position_m = AxisVector::Zero();  ///< [m] microrobot position per axis
  std::uint32_t sequence = 0;                  ///< tracker's frame counter
  double quality = 1.0;                        ///< [0..1] tracker's confidence; 0 means unusable
  /// [ns] when the measurement reached the controller, on the same clock as timestamp_ns (0 where the
  /// source does not say: the simulation)
  std::int64_t arrival_ns = 0;
};

/// Desired trajectory at one instant: y_d and its first two derivatives (Assumption 1: y_d in C^2).
struct Reference {
  AxisVector position_m = AxisVector::Zero();      ///< [m] y_d
  AxisVector velocity_mps = AxisVector::Zero();    ///< [m/s] y_d'
  AxisVector accel_mps2 = AxisVector::Zero();      ///< [m/s^2] y_d''
};

inline constexpr double kNsPerS = 1e9;

/// [s] from [ns]; the loop keeps time as integers so that long runs do not lose resolution.
constexpr double to_seconds(std::int64_t t_ns) { return static_cast<double>(t_ns) / kNsPerS; }

}  // namespace ema::control
