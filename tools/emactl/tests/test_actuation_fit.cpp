// The shared least-squares solver of emactl calibrate, and the excitation it is fed.
#include "tools/emactl/actuation_fit.hpp"
#include "tools/emactl/calibrate.hpp"

#include <gtest/gtest.h>

#include <random>

namespace ema::tools::emactl {
namespace {

Eigen::MatrixXd bench_matrix() {
  // config/axes_3d.toml's 8-coil matrix [T/m/A].
  Eigen::MatrixXd a(3, 8);
  a << 2.5e-3, 0.4e-3, -2.5e-3, -0.4e-3, 1.0e-3, 0.2e-3, -1.0e-3, -0.2e-3,
       0.3e-3, 2.5e-3, -0.3e-3, -2.5e-3, 0.2e-3, 1.0e-3, -0.2e-3, -1.0e-3,
       0.8e-3, 0.8e-3, 0.8e-3, 0.8e-3, -2.0e-3, -2.0e-3, -2.0e-3, -2.0e-3;
  return a;
}

TEST(EmactlFit, HadamardPatternsAreOrthogonalSoEachEntryHasSigmaOverFourC) {
  // 16 patterns of +-c on 8 coils: I^T I = 16 c^2 Id, so the covariance sigma^2 (I^T I)^-1 gives each
  // entry sigma / (4 c).
  const double c = 0.5, sigma = 1e-5;
  FitInput in;
  in.currents_a = excitation_patterns(8) * c;
  ASSERT_EQ(in.currents_a.rows(), 16);
  EXPECT_TRUE((in.currents_a.transpose() * in.currents_a).isApprox(16 * c * c * Eigen::MatrixXd::Identity(8, 8)));
  in.gradient_tpm = in.currents_a * bench_matrix().transpose();
  in.sigma_tpm = Eigen::VectorXd::Constant(16, sigma);
  const ActuationFit f = fit_actuation(in);
  ASSERT_TRUE(f.solved);
  EXPECT_NEAR(f.sigma_tpm_per_a(0, 0), sigma / (4 * c), 1e-15);
  EXPECT_TRUE(f.actuation_tpm_per_a.isApprox(bench_matrix(), 1e-9));
  EXPECT_EQ(f.rank, 3);
  EXPECT_EQ(f.dof, (16 - 8) * 3);
}

TEST(EmactlFit, NoisyReadingsAreRecoveredWithinTheirCovarianceAndTheResidualIsExplained) {
  const double c = 0.5, sigma = 2e-5;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01;
  FitInput in;
  in.currents_a = excitation_patterns(8) * c;
  in.gradient_tpm = in.currents_a * bench_matrix().transpose();
  for (Eigen::Index i = 0; i < in.gradient_tpm.size(); ++i) in.gradient_tpm.data()[i] += sigma * n01(rng);
  in.sigma_tpm = Eigen::VectorXd::Constant(16, sigma);
  const ActuationFit f = fit_actuation(in);
  ASSERT_TRUE(f.solved);
  // 24 entries, each within 4.5 sigma: all of them with probability 1 - 24 x 6.8e-6.
  const Eigen::MatrixXd z = (f.actuation_tpm_per_a - bench_matrix()).cwiseQuotient(f.sigma_tpm_per_a);
  EXPECT_LT(z.cwiseAbs().maxCoeff(), 4.5);
  EXPECT_TRUE(f.residual_explained()) << f.chi2 << " > " << f.chi2_limit;
}

TEST(EmactlFit, RankDeficientMatrixIsNamedAsSuch) {
  // z row = x row + y row: rank 2 on 3 axes.
  Eigen::MatrixXd a = bench_matrix();
  a.row(2) = a.row(0) + a.row(1);
  FitInput in;
  in.currents_a = excitation_patterns(8) * 0.5;
  in.gradient_tpm = in.currents_a * a.transpose();
  in.sigma_tpm = Eigen::VectorXd::Constant(16, 1e-5);
  const ActuationFit f = fit_actuation(in);
  ASSERT_TRUE(f.solved);
  EXPECT_EQ(f.rank, 2);
}

TEST(EmactlFit, ResidualBeyondTheNoiseIsNotExplained) {
  // One reading 20 sigma off, the rest exact. The residual of an outlier delta is delta (1 - h) in its
  // row and -h_jk delta elsewhere, of squared norm delta^2 (1 - h); the leverage of a Hadamard pattern is
  // h = 8 c^2 / (16 c^2) = 1/2, so chi2 = 400 x 0.5 = 200, beyond the 99.9 % point of 24 dof (51.2).
  FitInput in;
  in.currents_a = excitation_patterns(8) * 0.5;
  in.gradient_tpm = in.currents_a * bench_matrix().transpose();
  in.gradient_tpm(3, 1) += 20 * 1e-5;
  in.sigma_tpm = Eigen::VectorXd::Constant(16, 1e-5);
  const ActuationFit f = fit_actuation(in);
  EXPECT_NEAR(f.chi2, 200.0, 1e-6);
  EXPECT_FALSE(f.residual_explained());
}

TEST(EmactlFit, TooFewPatternsAreRefusedNamingTheCount) {
  FitInput in;
  in.currents_a = Eigen::MatrixXd::Identity(4, 8);
  in.gradient_tpm = Eigen::MatrixXd::Zero(4, 3);
  in.sigma_tpm = Eigen::VectorXd::Ones(4);
  const ActuationFit f = fit_actuation(in);
  EXPECT_FALSE(f.solved);
  EXPECT_NE(f.error.find("4 patterns for 8 coils"), std::string::npos);
}

TEST(EmactlFit, ChiSquarePointMatchesTheTable) {
  // Tables: chi2(0.999; 24) = 51.18, chi2(0.999; 10) = 29.59.
  EXPECT_NEAR(chi2_999(24), 51.18, 0.3);
  EXPECT_NEAR(chi2_999(10), 29.59, 0.3);
}

TEST(EmactlFit, DragInversionHoldsTheVelocityOfThePlant) {
  // Table 1: a1 = -153.6, a2 = -84.8, a3 = -1272, a4 = 5.7554, a5 = 164. At rest in still fluid the
  // acceleration a5 u + drag(v) must vanish.
  const control::PlantCoefficients p{-153.6, -84.8, -1272.0, 5.7554, 164.0};
  Eigen::VectorXd v(3);
  v << 2e-3, -1e-3, 0.5e-3;
  const Eigen::VectorXd u = gradient_for_velocity(p, v);
  // The drag of the velocity vector (control/plant.hpp), as the bench's fluid applies it.
  control::AxisVector w = control::AxisVector::Zero();
  w.head(3) = v;
  const control::AxisVector d = control::drag_accel(p, w, 3);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(d[k] + p.a5 * u[k], 0.0, 1e-12);
  // Small speeds: du/dv -> -a1 / a5 = 0.9366 T/m per m/s.
  EXPECT_NEAR(gradient_per_velocity(p, 1e-9), 153.6 / 164.0, 1e-3);
}

}  // namespace
}  // namespace ema::tools::emactl
