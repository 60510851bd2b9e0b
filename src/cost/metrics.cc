#include "cost/metrics.h"

#include <algorithm>
#include <cmath>

#include "common/batch_kernels.h"

namespace armtune {

MetricGrid MetricGrid::For(const JVec& q0, const JVec& qf, double duration, double h) {
  MetricGrid g;
  g.q0 = q0;
  g.qf = qf;
  g.h = h;
  g.n_points = static_cast<long>(std::floor(duration / h + 1e-9)) + 1;
  g.duration = duration;
  return g;
}

MetricGrid MetricGrid::For(const JVec& q0, const Reference& reference, double duration, double h) {
  MetricGrid g = For(q0, reference.final_value(), duration, h);
  g.tracking = !reference.is_step();
  g.has_final = reference.has_final_value();
  return g;
}

MetricAccumulator::MetricAccumulator(const MetricGrid& grid) : grid_(grid), nj_(grid.joints()) {
  last_outside_.fill(-1);
  for (int i = 0; i < nj_; ++i) {
    const double d = grid.qf[i] - grid.q0[i];
    span_[i] = std::abs(d);
    band_[i] = grid.settle_fraction * span_[i];
    dir_[i] = static_cast<double>((d > 0) - (d < 0));
  }
}

void MetricAccumulator::Add(const PointBatch& b) {
  const int n = b.n;
  if (n == 0) return;
  const double h = grid_.h;
  for (int i = 0; i < nj_; ++i) {
    const double* e = b.e[i];
    const double* tau = b.tau[i];
    kernels::JointBlock blk;
    blk.max_over = max_over_[i];
    blk.peak = peak_[i];
    blk.max_ae = max_ae_[i];
    // Tracking: the settling band applies to qf - q, not to e = q_d - q.
    alignas(64) double d[kBatch];
    if (grid_.tracking)
      for (int k = 0; k < n; ++k) d[k] = grid_.qf[i] - b.q[i][k];
    kernels::JointBlockSums(e, b.q[i], tau, grid_.tracking ? d : nullptr, n, static_cast<double>(count_) * h, h,
                            band_[i], dir_[i], grid_.qf[i], &blk);
    max_ae_[i] = blk.max_ae;
    const double se2 = blk.sum_e2, sae = blk.sum_ae, stae = blk.sum_tae, over = blk.max_over,
                 peak = blk.peak;
    const long outside = blk.last_outside;
    const double tv = blk.tv + std::abs(tau[0] - (count_ > 0 ? prev_tau_[i] : tau[0]));
    s_e2_[i] += se2;
    s_ae_[i] += sae;
    s_tae_[i] += stae;
    max_over_[i] = over;
    peak_[i] = peak;
    tv_[i] += tv;
    if (outside >= 0) last_outside_[i] = count_ + outside;
    if (count_ == 0) {
      first_e2_[i] = e[0] * e[0];
      first_ae_[i] = std::abs(e[0]);
      first_tae_[i] = 0.0;
    }
    last_e2_[i] = e[n - 1] * e[n - 1];
    last_ae_[i] = std::abs(e[n - 1]);
    last_tae_[i] = static_cast<double>(count_ + n - 1) * h * last_ae_[i];
    prev_tau_[i] = tau[n - 1];
  }
  // Joints in pairs through the two-joint kernel; an odd last joint with a zero partner.
  alignas(64) static constexpr double kZeros[kBatch] = {};
  double first2 = 0, last2 = 0;
  for (int i = 0; i < nj_; i += 2) {
    const double* a = b.tau[i];
    const double* c = i + 1 < nj_ ? b.tau[i + 1] : kZeros;
    s_tau2_ += kernels::SumSquares2(a, c, n);
    first2 += a[0] * a[0] + c[0] * c[0];
    last2 += a[n - 1] * a[n - 1] + c[n - 1] * c[n - 1];
  }
  if (count_ == 0) first_tau2_ = first2;
  last_tau2_ = last2;
  count_ += n;
}

Metrics MetricAccumulator::Finish() const {
  Metrics m;
  m.joints = nj_;
  m.ise_per_joint.setZero(nj_);
  m.overshoot_pct_per_joint.setZero(nj_);
  m.peak_torque_per_joint.setZero(nj_);
  const double h = grid_.h;
  auto trap = [&](double sum, double first, double last) {
    return count_ < 2 ? 0.0 : h * (sum - 0.5 * (first + last));
  };
  bool all_settled = true;
  double settle_max = 0;
  double max_ae = 0;
  for (int i = 0; i < nj_; ++i) {
    max_ae = std::max(max_ae, max_ae_[i]);
    m.ise_per_joint[i] = trap(s_e2_[i], first_e2_[i], last_e2_[i]);
    m.iae += trap(s_ae_[i], first_ae_[i], last_ae_[i]);
    m.itae += trap(s_tae_[i], first_tae_[i], last_tae_[i]);
    if (count_ > 0 && last_outside_[i] < count_ - 1) {
      // k / (1/h) when 1/h is a whole number: 5608 / 1000 prints as 5.608,
      // where 5608 * 0.001 would print as 5.6080000000000005.
      const double k = static_cast<double>(last_outside_[i] + 1), inv = std::round(1.0 / h);
      const double ts = std::abs(1.0 / h - inv) < 1e-9 * inv ? k / inv : k * h;
      m.settling_time_per_joint[i] = ts;
      settle_max = std::max(settle_max, ts);
    } else {
      all_settled = false;
    }
    m.overshoot_pct_per_joint[i] = span_[i] > 0 ? 100.0 * std::max(0.0, max_over_[i]) / span_[i] : 0.0;
    m.peak_torque_per_joint[i] = peak_[i];
    m.chattering_tv += tv_[i];
  }
  m.ise = m.ise_per_joint.sum();
  if (all_settled && grid_.has_final) m.settling_time = settle_max;
  m.overshoot_pct = m.overshoot_pct_per_joint.maxCoeff();
  m.max_error = max_ae;
  const double horizon = grid_.duration > 0 ? grid_.duration : static_cast<double>(count_ - 1) * h;
  m.rms_error = horizon > 0 ? std::sqrt(m.ise / horizon) : 0.0;
  m.has_final_value = grid_.has_final;
  if (!grid_.has_final) {
    m.settling_time_per_joint = {};
    m.overshoot_pct = 0;
    m.overshoot_pct_per_joint.setZero(nj_);
  }
  m.peak_torque = m.peak_torque_per_joint.maxCoeff();
  m.control_energy = trap(s_tau2_, first_tau2_, last_tau2_);
  return m;
}

Metrics ComputeMetrics(const std::vector<GridSample>& samples, MetricGrid grid) {
  grid.n_points = static_cast<long>(samples.size());
  MetricAccumulator acc(grid);
  PointBatch b;
  b.nj = grid.joints();
  for (size_t k = 0; k < samples.size(); ++k) {
    const int j = b.n++;
    b.t[j] = static_cast<double>(k) * grid.h;
    for (int i = 0; i < b.nj; ++i) {
      b.q[i][j] = samples[k].q[i];
      b.e[i][j] = grid.qf[i] - samples[k].q[i];
      b.tau[i][j] = samples[k].tau[i];
    }
    if (b.n == kBatch || k + 1 == samples.size()) {
      acc.Add(b);
      b.n = 0;
    }
  }
  return acc.Finish();
}

}  // namespace armtune
