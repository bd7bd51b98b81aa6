// The plant's integration step (docs/physics.md, "Integration step"): RK4 at the default 1 ms, the loop
// period, follows a closed-loop run as a step a hundred times finer does, within the bound that RK4's
// error term sets; coils with an L/R step at a tenth of it whatever substep_s asks.
#include "closed_loop/sim_fixture.hpp"

#include "sim_hal/sim_plant.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ema::testing {
namespace {

TEST(IntegrationStep, TheLoopPeriodFollowsAHundredTimesFinerStepWithinRk4sErrorBound) {
  const firmware::Scenario shipped_cfg = shipped("feasible_eq29_1d.toml");
  const double h = shipped_cfg.sim.substep_s;
  ASSERT_EQ(h, firmware::kDefaultSubstepS) << "the scenario leaves the substep at its default";
  ASSERT_EQ(h, 1.0 / shipped_cfg.rate_hz) << "which is the loop period at 1 kHz";
  firmware::Scenario fine_cfg = shipped_cfg;
  fine_cfg.sim.substep_s = h / 100.0;
  const SimRun coarse = run(shipped_cfg);
  const SimRun fine = run(fine_cfg);
  ASSERT_EQ(coarse.samples.size(), fine.samples.size());

  // The bound. About a relative velocity w the drag relaxes v at rate lambda = -d(drag)/dw (a1 dominates
  // at these speeds; the slope is taken over the run's speeds below). One RK4 step of the linear part
  // v' = lambda (v_eq - v) misses exp(-z) by z^5 / 120 of the deviation v - v_eq, z = lambda h, and that
  // deviation is |dv/dt| / lambda. The step's error then decays by exp(-z) a step, so the errors sum to at
  // most 1 / (1 - exp(-z)) of one, and the position, open loop, integrates that velocity error over the
  // run: |dy| <= duration (z^5 / 120) (a_max / lambda) / (1 - exp(-z)). The loop's feedback on the
  // position only corrects it, so this bounds the closed loop too.
  const control::PlantCoefficients& c = shipped_cfg.plant;
  double w_max = 0.0, a_max = 0.0;
  for (std::size_t k = 0; k + 1 < fine.samples.size(); ++k) {
    const firmware::PlantTruth& t = *fine.samples[k].truth;
    w_max = std::max(w_max, std::abs(t.velocity_mps[0] - t.flow_mps[0]));
    a_max = std::max(a_max, std::abs(fine.samples[k + 1].truth->velocity_mps[0] - t.velocity_mps[0]) * shipped_cfg.rate_hz);
  }
  // d/dw of a1 w + a2 |w| w + a3 |w| w / (1 + a4 sqrt|w|) for w >= 0, largest at w_max for these signs
  // (every coefficient's term grows in magnitude with |w|).
  const double s = std::sqrt(w_max);
  const double lambda = std::abs(c.a1) + 2.0 * std::abs(c.a2) * w_max +
                        std::abs(c.a3) * w_max * (2.0 + 1.5 * c.a4 * s) / ((1.0 + c.a4 * s) * (1.0 + c.a4 * s));
  const double z = lambda * h;
  const double bound = shipped_cfg.sim.duration_s * (std::pow(z, 5) / 120.0) * (a_max / lambda) / (1.0 - std::exp(-z));
  ASSERT_GT(a_max, 0.0);
  // Far below what the loop can see: the tracker's 1-sigma is 10 um.
  ASSERT_LT(bound, 0.1 * shipped_cfg.sim.sensor.noise_sigma_m);

  double worst = 0.0;
  for (std::size_t k = 0; k < coarse.samples.size(); ++k) {
    ASSERT_EQ(coarse.samples[k].record.t_ns, fine.samples[k].record.t_ns);
    worst = std::max(worst, std::abs(coarse.samples[k].truth->position_m[0] - fine.samples[k].truth->position_m[0]));
  }
  std::printf("largest position difference %.3g m, bound %.3g m\n", worst, bound);
  EXPECT_LE(worst, bound) << "lambda " << lambda << " 1/s, a_max " << a_max << " m/s^2";
  EXPECT_EQ(coarse.summary.verdict, fine.summary.verdict);
}

TEST(IntegrationStep, CoilsWithAnLROverRStepAtATenthOfItWhateverTheSubstepAsks) {
  // With L/R = 2 ms a substep of the loop period would hold each substep's current over a half of L/R;
  // the plant steps at L/R / 10 = 0.2 ms instead, so asking for 1 ms or for 0.2 ms is the same run.
  const firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  auto plant = [&](double substep_s) {
    sim::SimPlantConfig pc = firmware::plant_config(cfg);
    pc.coil_time_constant_s = 2e-3;
    pc.substep_s = substep_s;
    return sim::SimPlant(pc);
  };
  sim::SimPlant asked_coarse = plant(1e-3), asked_tenth = plant(2e-4), finer = plant(1e-4);
  const control::CoilVector i = control::CoilVector::Constant(firmware::plant_config(cfg).actuation.cols(), 1.0);
  for (int k = 1; k <= 50; ++k) {
    for (sim::SimPlant* p : {&asked_coarse, &asked_tenth, &finer}) {
      p->set_current_setpoints((k / 10) % 2 ? -i : i);
      p->advance_to(static_cast<std::int64_t>(k) * 1'000'000);
    }
    ASSERT_EQ(asked_coarse.position_m()[0], asked_tenth.position_m()[0]) << "ms " << k;
    ASSERT_EQ(asked_coarse.velocity_mps()[0], asked_tenth.velocity_mps()[0]) << "ms " << k;
  }
  // And a finer substep than a tenth is kept: it is a different run.
  EXPECT_NE(asked_coarse.velocity_mps()[0], finer.velocity_mps()[0]);
}

}  // namespace
}  // namespace ema::testing
