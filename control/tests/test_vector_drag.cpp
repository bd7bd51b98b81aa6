// The drag in vector form (control/plant.hpp): against a direct evaluation of the formula, and the
// one-axis case the same double as the scalar form.
#include "control/authority.hpp"
#include "control/glc.hpp"
#include "control/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace ema::control {
namespace {

const PlantCoefficients kPlant = coefficients(PhysicalParams{});

/// A random relative velocity over `axes` axes: a uniform direction (normalised Gaussian) times a speed
/// log-uniform over 1 um/s .. 0.1 m/s, the range from a robot at rest to beyond the paper's peak flow.
AxisVector random_vector(std::mt19937_64& rng, int axes) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> log_speed(std::log(1e-6), std::log(0.1));
  AxisVector d = AxisVector::Zero();
  for (int k = 0; k < axes; ++k) d[k] = gauss(rng);
  return std::exp(log_speed(rng)) * d / d.norm();
}

/// The formula written out once more, independently of plant.hpp: |w| from std::hypot, and the drag as
/// the scalar factor a1 + a2 |w| + a3 |w| / (1 + a4 sqrt|w|) times the vector w.
AxisVector direct_drag(const AxisVector& w) {
  const double n = std::hypot(w[0], w[1], w[2]);
  const double factor = kPlant.a1 + kPlant.a2 * n + kPlant.a3 * n / (1.0 + kPlant.a4 * std::sqrt(n));
  return factor * w;
}

TEST(VectorDrag, MatchesTheFormulaForRandomVectors) {
  // Both evaluate the same real number in a few operations (a dozen roundings), so they agree to a few
  // ulp of the largest term: 1e-13 relative to |drag| leaves a factor of about 50 over that.
  std::mt19937_64 rng(20261220);
  for (int axes : {2, 3}) {
    for (int i = 0; i < 2000; ++i) {
      const AxisVector w = random_vector(rng, axes);
      const AxisVector expected = direct_drag(w);
      const AxisVector d = drag_accel(kPlant, w, axes);
      for (int k = 0; k < kMaxAxes; ++k) EXPECT_NEAR(d[k], expected[k], 1e-13 * expected.norm()) << axes << " " << i;
    }
  }
}

TEST(VectorDrag, PlantAccelerationIsTheDragPlusTheMagneticTerm) {
  // dv/dt = D(v - v_f) + a5 u with every vector random: the same direct evaluation plus a5 u.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> grad(-1e-2, 1e-2);
  for (int i = 0; i < 1000; ++i) {
    const AxisVector v = random_vector(rng, 3), f = random_vector(rng, 3);
    const AxisVector u(grad(rng), grad(rng), grad(rng));
    const AxisVector expected = direct_drag(v - f) + kPlant.a5 * u;
    const AxisVector a = plant_accel(kPlant, v, f, u, 3);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], expected[k], 1e-13 * expected.norm() + 1e-15) << i;
  }
}

TEST(VectorDrag, OpposesTheRelativeVelocityWithTheOneAxisMagnitudeAtItsSpeed) {
  // D(s d) = drag_accel(s) d for |d| = 1: anti-parallel to w, and as strong as along one axis at the same
  // speed, in every direction (the authority at the cap is therefore direction-free: authority.hpp).
  std::mt19937_64 rng(11);
  for (int i = 0; i < 1000; ++i) {
    const AxisVector w = random_vector(rng, 3);
    const AxisVector d = drag_accel(kPlant, w, 3);
    const double s = w.norm();
    EXPECT_NEAR(d.norm(), std::abs(drag_accel(kPlant, s)), 1e-13 * d.norm());
    EXPECT_NEAR(d.dot(w), -d.norm() * s, 1e-12 * d.norm() * s);  // cos = -1
  }
}

TEST(VectorDrag, DiffersFromThePerAxisFormOffTheAxes) {
  // Along the diagonal w = (s, s) / sqrt(2) the vector form uses |w| = s in every component, the per-axis
  // form |w_k| = s / sqrt(2): their difference in component k is
  //   (a2 (s - s/sqrt2) + a3 (s / (1 + a4 sqrt s) - (s/sqrt2) / (1 + a4 sqrt(s/sqrt2)))) s/sqrt2,
  // non-zero for every s > 0; along an axis the two agree.
  const double s = 2e-3, h = s / std::sqrt(2.0);
  const AxisVector diag(h, h, 0.0);
  const AxisVector vec = drag_accel(kPlant, diag, 2);
  const AxisVector per = drag_accel(kPlant, diag, 2, DragModel::kPerAxis);
  const double expected = (kPlant.a2 * (s - h) + kPlant.a3 * (s / (1.0 + kPlant.a4 * std::sqrt(s)) -
                                                               h / (1.0 + kPlant.a4 * std::sqrt(h)))) * h;
  EXPECT_NEAR(vec[0] - per[0], expected, 1e-12 * std::abs(expected));
  EXPECT_LT(vec[0] - per[0], 0.0);  // a2, a3 < 0 and s > s/sqrt2: the vector form drags harder
  const AxisVector axis(s, 0.0, 0.0);
  EXPECT_EQ(drag_accel(kPlant, axis, 2), drag_accel(kPlant, axis, 2, DragModel::kPerAxis));
}

/// Relative velocities of every sign and magnitude, zero, subnormals and the extremes included.
std::vector<double> one_axis_values() {
  std::vector<double> w = {0.0, -0.0, 1e-300, -1e-300, std::numeric_limits<double>::denorm_min(),
                           -std::numeric_limits<double>::min(), 1e150, -1e150, 0.035, -0.07525, 3e-3};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> exponent(-12.0, 1.0);
  std::bernoulli_distribution sign(0.5);
  for (int i = 0; i < 100000; ++i) w.push_back((sign(rng) ? -1.0 : 1.0) * std::pow(10.0, exponent(rng)));
  return w;
}

TEST(VectorDrag, OneAxisIsTheScalarFormBitForBit) {
  // EXPECT_EQ, not NEAR: the one-axis vector form must be the same double as the scalar form (which the
  // estimator uses and the former plant integrated), for every value.
  for (const double w : one_axis_values()) {
    AxisVector v = AxisVector::Zero();
    v[0] = w;
    const AxisVector d = drag_accel(kPlant, v, 1);
    EXPECT_EQ(d[0], drag_accel(kPlant, w)) << w;
    EXPECT_EQ(d[1], 0.0);
    EXPECT_EQ(d[2], 0.0);
  }
}

TEST(VectorDrag, PerAxisFormIsTheScalarFormOnEachAxisBitForBit) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 10000; ++i) {
    const AxisVector w = random_vector(rng, 3);
    const AxisVector d = drag_accel(kPlant, w, 3, DragModel::kPerAxis);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(d[k], drag_accel(kPlant, w[k]));
  }
}

TEST(VectorDrag, OneAxisRk4IsTheScalarRk4BitForBit) {
  // 5 s of the 10 kHz plant step (50000 steps) under a varying gradient and flow: the vector step with
  // one axis and the scalar rk4_step (the former plant's integrator) stay the same double throughout.
  AxisState scalar{1e-3, 0.0};
  PlantState vec;
  vec.position_m[0] = 1e-3;
  const double dt = 1e-4;
  for (int i = 0; i < 50000; ++i) {
    const double t = i * dt;
    const double u = 8e-3 * std::sin(3.1 * t), f0 = 3e-3 * (1.0 + std::sin(t)), fm = 3e-3 * (1.0 + std::sin(t + 0.5 * dt)),
                 f1 = 3e-3 * (1.0 + std::sin(t + dt));
    scalar = rk4_step(kPlant, scalar, u, f0, fm, f1, dt);
    vec = rk4_step(kPlant, vec, AxisVector(u, 0, 0), AxisVector(f0, 0, 0), AxisVector(fm, 0, 0), AxisVector(f1, 0, 0),
                   dt, 1);
    ASSERT_EQ(vec.position_m[0], scalar.position_m) << i;
    ASSERT_EQ(vec.velocity_mps[0], scalar.velocity_mps) << i;
  }
  EXPECT_EQ(vec.position_m[1], 0.0);
  EXPECT_EQ(vec.velocity_mps[2], 0.0);
}

TEST(VectorDrag, FeedforwardOfOneAxisIsTheScalarFeedforward) {
  for (const double w : {-0.07525, -0.035, -3e-3, 0.0, 2e-3, 0.01}) {
    const AxisVector u = feedforward_gradient_tpm(kPlant, AxisVector(w, 0, 0), AxisVector(0.01, 0, 0),
                                                  AxisVector(3e-3, 0, 0), 1);
    EXPECT_EQ(u[0], feedforward_gradient_tpm(kPlant, w, 0.01, 3e-3));
  }
}

TEST(VectorDrag, GlcRequestLinearisesEveryAxisExactlyUnderTheCoupledDrag) {
  // Substituting the request into the vector plant gives tau2 y_k'' + tau1 y_k' + y_k = v_k on every axis
  // (the derivation in glc.hpp), for random states, references and flows in 3 axes.
  const GlcGains gains = derive_gains({0.05, 0.05, 0.1, IntegralRule::kImc});
  const GlcController glc(kPlant, gains, 3, true);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> pos(-5e-3, 5e-3);
  for (int i = 0; i < 1000; ++i) {
    Reference ref;
    ref.position_m = AxisVector(pos(rng), pos(rng), pos(rng));
    ref.velocity_mps = random_vector(rng, 3);
    ref.accel_mps2 = 10.0 * random_vector(rng, 3);
    StateEstimate est;
    est.position_m = AxisVector(pos(rng), pos(rng), pos(rng));
    est.velocity_mps = random_vector(rng, 3);
    est.flow_mps = random_vector(rng, 3);
    const LawStep s = glc.compute(ref, est);
    const AxisVector ydd = plant_accel(kPlant, est.velocity_mps, est.flow_mps, s.request_tpm, 3);
    for (int k = 0; k < 3; ++k) {
      const double lhs = gains.tau2_s2 * ydd[k] + gains.tau1_s * est.velocity_mps[k] + est.position_m[k];
      // v is of the order of the positions (1e-2 m); the cancellation leaves rounding of that order.
      EXPECT_NEAR(lhs, s.outer_v_m[k], 1e-15 + 1e-13 * std::abs(s.outer_v_m[k])) << i << " " << k;
    }
  }
}

}  // namespace
}  // namespace ema::control
