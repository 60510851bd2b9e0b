#include "ident/identify.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "common/error.h"
#include "common/parallel.h"
#include "ident/filter.h"
#include "ident/regressor.h"
#include "model/chain_arm.h"

namespace armtune::ident {

std::string IdentifySpec::Validate() const {
  if (!(cutoff_hz > 0) || !std::isfinite(cutoff_hz)) return fmt::format("cutoff_hz = {}: must be > 0 Hz", cutoff_hz);
  if (filter_order < 1 || filter_order > 8) return fmt::format("filter_order = {}: must be 1..8", filter_order);
  if (!(validation_fraction >= 0 && validation_fraction < 1))
    return fmt::format("validation_fraction = {}: must be in [0, 1)", validation_fraction);
  if (!(max_relative_std > 0) || !std::isfinite(max_relative_std))
    return fmt::format("max_relative_std = {}: must be > 0", max_relative_std);
  if (!(prior_weight > 0) || !std::isfinite(prior_weight)) return fmt::format("prior_weight = {}: must be > 0", prior_weight);
  if (!(min_speed >= 0 && min_speed <= 10)) return fmt::format("min_speed = {}: must lie in [0, 10] rad/s", min_speed);
  if (threads < 0 || threads > kMaxThreads) return fmt::format("threads = {}: must be 0..{} (0: all cores)", threads, kMaxThreads);
  return "";
}

ProcessedLog Preprocess(const RobotLog& log, const IdentifySpec& spec) {
  const long n = log.samples();
  if (n < 3) throw InputError(fmt::format("{}: {} samples; identification needs a log of many", log.source, n));
  const double h = (log.t[n - 1] - log.t[0]) / static_cast<double>(n - 1);
  for (long i = 0; i + 1 < n; ++i) {
    const double dt = log.t[i + 1] - log.t[i];
    if (std::abs(dt - h) > 0.01 * h)
      throw InputError(fmt::format("{}: samples {} and {} (t = {} and {} s) are {:.6g} s apart, the log's mean interval is {:.6g} s: "
                                   "identification needs uniformly sampled logs (every interval within 1 % of the mean)",
                                   log.source, i + 1, i + 2, log.t[i], log.t[i + 1], dt, h));
  }
  ProcessedLog out;
  out.rate_hz = 1 / h;
  if (!(spec.cutoff_hz < out.rate_hz / 2))
    throw InputError(fmt::format("{}: [identify] cutoff_hz = {} is not below half the log's sample rate {:.6g} Hz", log.source,
                                 spec.cutoff_hz, out.rate_hz));
  const LowPass lp(spec.filter_order, spec.cutoff_hz, out.rate_hz);
  const long edge = lp.EdgeSamples(), need = 2 * edge + std::max<long>(lp.PadSamples(), 20);
  if (n < need)
    throw InputError(fmt::format("{}: {} samples; the filter at [identify] cutoff_hz = {} Hz trims {} at each end and needs "
                                 "at least {} ({:.3g} s at {:.6g} Hz)",
                                 log.source, n, spec.cutoff_hz, edge, need, static_cast<double>(need) * h, out.rate_hz));
  const long joints = log.q.cols(), kept = n - 2 * edge;
  out.trimmed = edge;
  out.t0 = log.t[edge];
  SampleSet& s = out.samples;
  s.q.resize(kept, joints), s.dq.resize(kept, joints), s.ddq.resize(kept, joints), s.tau.resize(kept, joints);
  for (long j = 0; j < joints; ++j) {
    const Eigen::VectorXd q = lp.FiltFilt(log.q.col(j));
    Eigen::VectorXd dq, ddq;
    if (log.has_rates()) {
      dq = lp.FiltFilt(log.dq.col(j));
      ddq = Derivative(dq, h);
    } else {
      dq = Derivative(q, h);
      ddq = SecondDerivative(q, h);
    }
    s.q.col(j) = q.segment(edge, kept);
    s.dq.col(j) = dq.segment(edge, kept);
    s.ddq.col(j) = ddq.segment(edge, kept);
    s.tau.col(j) = log.tau.col(j).segment(edge, kept);
  }
  return out;
}

namespace {

void CheckJoints(const ChainArm& arm, const RobotLog& log) {
  if (static_cast<int>(log.q.cols()) != arm.joints() || log.joints != arm.joint_names())
    throw InputError(fmt::format("{}: the log is for {} joints, the arm has {}", log.source, log.q.cols(), arm.joints()));
}

// The measured and predicted torques the report draws: samples [a, b) of ps,
// thinned to at most 4000, timed from t0 at `rate`.
void FillTorquePlot(const RigidChain& chain, double vf, const SampleSet& ps, long a, long b, double t0, double rate,
                    long joints, Identification* id) {
  const long stride = std::max<long>(1, (b - a + 3999) / 4000);
  id->plot_identified = PredictTorque(chain, vf, id->base, ps, a, b, stride, id->fit.beta);
  id->plot_prior = PredictTorque(chain, vf, id->base, ps, a, b, stride, id->prior);
  const long rows = id->plot_identified.rows();
  id->plot_t.resize(rows);
  id->plot_measured.resize(rows, joints);
  for (long i = 0; i < rows; ++i) {
    id->plot_t[i] = t0 + static_cast<double>(a + i * stride) / rate;
    id->plot_measured.row(i) = ps.tau.row(a + i * stride);
  }
}

}  // namespace

Identification Identify(const ChainArm& arm, const RobotLog& log, const RobotLog* validate, const IdentifySpec& spec) {
  CheckJoints(arm, log);
  if (validate) CheckJoints(arm, *validate);
  const RigidChain& chain = arm.rigid();
  const double vf = arm.drives().friction_velocity;
  const int threads = ResolveThreads(spec.threads, 0);
  Identification id;
  id.spec = spec;
  id.log_source = log.source;
  id.names = ParameterNames(arm.link_names(), arm.joint_names());
  id.base = FindBaseParameters(chain, vf, id.names);
  id.prior_pi = ParametersOf(chain, arm.drives());
  id.prior = id.base.projection * id.prior_pi;
  const ProcessedLog train = Preprocess(log, spec);
  id.rate_hz = train.rate_hz;
  id.trimmed = train.trimmed;
  const long total = train.samples.size();
  long train_end = total;
  std::optional<ProcessedLog> other;
  const SampleSet* val = nullptr;
  long val_begin = 0, val_end = 0;
  if (validate) {
    other = Preprocess(*validate, spec);
    val = &other->samples;
    val_end = val->size();
    id.validation_source = validate->source;
  } else if (spec.validation_fraction > 0) {
    train_end = total - static_cast<long>(std::floor(spec.validation_fraction * static_cast<double>(total)));
    val = &train.samples;
    val_begin = train_end, val_end = total;
    id.validation_source = fmt::format("{} (its last {:g} %)", log.source, 100 * spec.validation_fraction);
  }
  const long p_base = id.base.rank(), joints = arm.joints();
  if (train_end * joints <= p_base)
    throw InputError(fmt::format("{}: {} samples after filtering and the held-out part; the fit of {} base parameters needs "
                                 "more than {}",
                                 log.source, train_end, p_base, p_base / joints));
  const Normal n = Accumulate(chain, vf, id.base, train.samples, 0, train_end, threads, spec.min_speed);
  id.train_samples = train_end;
  id.fit = FitBase(n, id.prior);
  id.train_rms = id.fit.rms;
  id.prior_train_rms = PredictionRms(n, id.prior);
#ifdef ARMTUNE_HAVE_CONSISTENT
  id.consistent = FitConsistent(id.base, id.fit, id.prior_pi, spec.prior_weight);
  const Eigen::VectorXd consistent_beta = id.base.projection * id.consistent->pi;
  id.consistent_train_rms = PredictionRms(n, consistent_beta);
#endif
  if (val && val_end > val_begin) {
    const Normal v = Accumulate(chain, vf, id.base, *val, val_begin, val_end, threads, spec.min_speed);
    id.validation_samples = val_end - val_begin;
    id.validation_rms = PredictionRms(v, id.fit.beta);
    id.prior_validation_rms = PredictionRms(v, id.prior);
#ifdef ARMTUNE_HAVE_CONSISTENT
    id.consistent_validation_rms = PredictionRms(v, consistent_beta);
#endif
  }
  id.plot_source = val ? id.validation_source : log.source;
  FillTorquePlot(chain, vf, val ? *val : train.samples, val ? val_begin : 0, val ? val_end : train_end,
                 val && other ? other->t0 : train.t0, val && other ? other->rate_hz : id.rate_hz, joints, &id);
  id.relative_std.resize(p_base);
  for (long i = 0; i < p_base; ++i) {
    const double scale = std::max(std::abs(id.fit.beta[i]), std::abs(id.prior[i]));
    id.relative_std[i] = scale > 0 ? id.fit.std_error[i] / scale : std::numeric_limits<double>::infinity();
    if (!id.fit.identifiable[static_cast<size_t>(i)] || !(id.relative_std[i] <= spec.max_relative_std))
      id.poorly_excited.push_back(static_cast<int>(i));
  }
  return id;
}

}  // namespace armtune::ident
