// Metrics on synthetic signals whose values are known in closed form.
#include <cmath>

#include <gtest/gtest.h>

#include "cost/metrics.h"

namespace armtune {
namespace {

// q_i(t) = qf_i - a_i exp(-t/tc): e_i = a_i exp(-t/tc), starting at q0 = qf - a.
struct Decay {
  Vec2 a{1.2, -0.7};
  double tc = 0.5, T = 4.0, h = 1e-3;
  Vec2 qf{0.3, -1.0};
  MetricGrid Grid() const { return MetricGrid::For(qf - a, qf, T, h); }
  std::vector<GridSample> Samples() const {
    std::vector<GridSample> s;
    const long n = Grid().n_points;
    for (long k = 0; k < n; ++k) {
      const double t = k * h;
      s.push_back({qf - a * std::exp(-t / tc), Vec2(std::sin(t), 2.0)});
    }
    return s;
  }
  // Exact trapezoid sum of c^k r^k (k = 0..N) times h: a geometric series.
  double TrapGeometric(double c0, double r, long N) const {
    const double sum = c0 * (1 - std::pow(r, N + 1)) / (1 - r);
    return h * (sum - 0.5 * c0 * (1 + std::pow(r, N)));
  }
};

TEST(Metrics, IntegralsOfExponentialDecayMatchClosedForms) {
  const Decay d;
  const Metrics m = ComputeMetrics(d.Samples(), d.Grid());
  const long N = d.Grid().n_points - 1;
  // ISE: the trapezoid sum of a^2 exp(-2t/tc) is a geometric series (exact to rounding)...
  const double r2 = std::exp(-2 * d.h / d.tc);
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(m.ise_per_joint[i], d.TrapGeometric(d.a[i] * d.a[i], r2, N), 1e-12);
  // ...and converges to the integral a^2 tc/2 (1 - exp(-2T/tc)) at O(h^2) ~ 1e-6.
  const double ise_exact = d.a.squaredNorm() * d.tc / 2 * (1 - std::exp(-2 * d.T / d.tc));
  EXPECT_NEAR(m.ise, ise_exact, 3e-6 * ise_exact);
  const double r1 = std::exp(-d.h / d.tc);
  const double iae_trap = d.TrapGeometric(std::abs(d.a[0]), r1, N) + d.TrapGeometric(std::abs(d.a[1]), r1, N);
  EXPECT_NEAR(m.iae, iae_trap, 1e-12);
  const double iae_exact = d.a.cwiseAbs().sum() * d.tc * (1 - std::exp(-d.T / d.tc));
  EXPECT_NEAR(m.iae, iae_exact, 3e-6 * iae_exact);
  // ITAE: int t |a| e^{-t/tc} = |a| tc^2 (1 - e^{-T/tc} (1 + T/tc)); trapezoid O(h^2).
  const double itae_exact =
      d.a.cwiseAbs().sum() * d.tc * d.tc * (1 - std::exp(-d.T / d.tc) * (1 + d.T / d.tc));
  EXPECT_NEAR(m.itae, itae_exact, 3e-6 * itae_exact);
  // tau = (sin t, 2): energy = int sin^2 + 4 = T/2 - sin(2T)/4 + 4T.
  const double energy = d.T / 2 - std::sin(2 * d.T) / 4 + 4 * d.T;
  EXPECT_NEAR(m.control_energy, energy, 1e-6 * energy);
}

TEST(Metrics, SettlingTimeOfExponentialDecayIsTheFirstGridPointInTheBand) {
  const Decay d;
  const Metrics m = ComputeMetrics(d.Samples(), d.Grid());
  // |e| <= 0.02 |a|  <=>  t >= tc ln 50: the first grid point at or after it.
  const double ts = std::ceil(d.tc * std::log(50.0) / d.h) * d.h;
  ASSERT_TRUE(m.settling_time_per_joint[0] && m.settling_time_per_joint[1]);
  EXPECT_NEAR(*m.settling_time_per_joint[0], ts, 1e-12);
  EXPECT_NEAR(*m.settling_time_per_joint[1], ts, 1e-12);
  EXPECT_NEAR(*m.settling_time, ts, 1e-12);
  EXPECT_EQ(m.overshoot_pct, 0.0);  // a monotone approach never overshoots
}

TEST(Metrics, SettlingTimeCountsTheLastExitFromTheBand) {
  // Joint 1 moves 0 -> 1; inside the band from k = 10 except a blip at k = 50.
  MetricGrid g;
  g.q0 = Vec2(0, 0);
  g.qf = Vec2(1, 2);
  g.h = 0.01;
  std::vector<GridSample> s(200);
  for (int k = 0; k < 200; ++k) {
    s[k].q = Vec2(k < 10 ? 0.5 : 1.0, 2.0);
    if (k == 50) s[k].q[0] = 1.021;  // 2.1% off: outside the 2% band
  }
  const Metrics m = ComputeMetrics(s, g);
  EXPECT_NEAR(*m.settling_time_per_joint[0], 0.51, 1e-12);
  // Joint 2 never moves (qf = q0 = 2, zero band) and sits exactly on target.
  EXPECT_NEAR(*m.settling_time_per_joint[1], 0.0, 1e-12);
  EXPECT_NEAR(*m.settling_time, 0.51, 1e-12);
  EXPECT_NEAR(m.overshoot_pct_per_joint[0], 2.1, 1e-9);
  EXPECT_EQ(m.overshoot_pct_per_joint[1], 0.0);
}

TEST(Metrics, NotSettledWhenTheLastSampleIsOutsideTheBand) {
  MetricGrid g;
  g.q0 = Vec2(0, 0);
  g.qf = Vec2(1, 1);
  g.h = 0.1;
  std::vector<GridSample> s(30);
  for (int k = 0; k < 30; ++k) s[k].q = Vec2(1.0, k == 29 ? 0.9 : 1.0);
  const Metrics m = ComputeMetrics(s, g);
  EXPECT_TRUE(m.settling_time_per_joint[0].has_value());
  EXPECT_FALSE(m.settling_time_per_joint[1].has_value());
  EXPECT_FALSE(m.settling_time.has_value());
}

TEST(Metrics, OvershootIsMeasuredAlongTheDirectionOfTheMove) {
  MetricGrid g;
  g.q0 = Vec2(0, 2);   // joint 1 moves up by 2, joint 2 moves down by 2
  g.qf = Vec2(2, 0);
  g.h = 0.1;
  std::vector<GridSample> s(5);
  const double q1[5] = {0, 1.5, 2.5, 2.1, 2.0};     // peak 0.5 past the target: 25%
  const double q2[5] = {2, 0.5, -0.3, 0.1, 0.0};    // dips 0.3 below: 15%
  for (int k = 0; k < 5; ++k) s[k].q = Vec2(q1[k], q2[k]);
  const Metrics m = ComputeMetrics(s, g);
  EXPECT_NEAR(m.overshoot_pct_per_joint[0], 25.0, 1e-9);
  EXPECT_NEAR(m.overshoot_pct_per_joint[1], 15.0, 1e-9);
  EXPECT_NEAR(m.overshoot_pct, 25.0, 1e-9);
}

TEST(Metrics, TotalVariationAndPeakOfAStaircase) {
  MetricGrid g;
  g.h = 0.01;
  // tau1 steps 0, 3, 3, -2, -2, 5 ... repeated; tau2 constant.
  const double steps[6] = {0, 3, 3, -2, -2, 5};
  std::vector<GridSample> s(600);
  double tv = 0;
  for (int k = 0; k < 600; ++k) {
    s[k].tau = Vec2(steps[k % 6], -7.5);
    if (k > 0) tv += std::abs(s[k].tau[0] - s[k - 1].tau[0]);
  }
  const Metrics m = ComputeMetrics(s, g);
  // Per cycle: 3 + 0 + 5 + 0 + 7 + 5 (wrap 5 -> 0) = 20; 100 cycles minus the last wrap.
  EXPECT_DOUBLE_EQ(tv, 1995.0);
  EXPECT_DOUBLE_EQ(m.chattering_tv, 1995.0);
  EXPECT_DOUBLE_EQ(m.peak_torque_per_joint[0], 5.0);
  EXPECT_DOUBLE_EQ(m.peak_torque_per_joint[1], 7.5);
  EXPECT_DOUBLE_EQ(m.peak_torque, 7.5);
}

TEST(Metrics, ResultDoesNotDependOnHowPointsAreBatched) {
  const Decay d;
  const std::vector<GridSample> samples = d.Samples();
  const Metrics whole = ComputeMetrics(samples, d.Grid());
  MetricAccumulator acc(d.Grid());
  PointBatch b;
  for (size_t k = 0; k < samples.size(); ++k) {
    const int j = b.n++;
    for (int i = 0; i < 2; ++i) {
      b.q[i][j] = samples[k].q[i];
      b.e[i][j] = d.qf[i] - samples[k].q[i];
      b.tau[i][j] = samples[k].tau[i];
    }
    if (b.n == 7 || k + 1 == samples.size()) {  // odd block size, across 64-point batches
      acc.Add(b);
      b.n = 0;
    }
  }
  const Metrics split = acc.Finish();
  EXPECT_NEAR(split.ise, whole.ise, 1e-12 * whole.ise);
  EXPECT_NEAR(split.itae, whole.itae, 1e-12 * whole.itae);
  EXPECT_NEAR(split.chattering_tv, whole.chattering_tv, 1e-12 * whole.chattering_tv);
  EXPECT_EQ(*split.settling_time, *whole.settling_time);
}

}  // namespace
}  // namespace armtune
