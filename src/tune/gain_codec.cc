#include "tune/gain_codec.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>

#include "common/error.h"
#include "common/fast_math.h"

namespace armtune {
namespace {

std::vector<double> Flatten(const ControllerGains& g, bool per_joint) {
  const PidGains& p = std::holds_alternative<PidGains>(g) ? std::get<PidGains>(g) : std::get<PidSmcGains>(g).pid;
  std::vector<double> v;
  for (int i = 0; i < p.joints(); ++i) v.insert(v.end(), {p.kp[i], p.kd[i], p.ki[i]});
  if (const auto* s = std::get_if<PidSmcGains>(&g)) {
    if (per_joint) {
      for (int i = 0; i < p.joints(); ++i) v.push_back(s->k_sal[i]);
      for (int i = 0; i < p.joints(); ++i) v.push_back(s->sigma[i]);
    } else {
      v.insert(v.end(), {s->k_sal[0], s->sigma[0]});
    }
  }
  return v;
}

}  // namespace

GainCodec::GainCodec(const ControllerGains& reference, const TuningSpec& spec)
    : kind_(KindOf(reference)), per_joint_(spec.per_joint_smc), n_(JointsOf(reference)) {
  for (int i = 1; i <= n_; ++i)
    names_.insert(names_.end(), {fmt::format("Kp{}", i), fmt::format("Kd{}", i), fmt::format("Ki{}", i)});
  if (kind_ == ControllerKind::kPidSmc) {
    if (per_joint_) {
      for (int i = 1; i <= n_; ++i) names_.push_back(fmt::format("Ksal{}", i));
      for (int i = 1; i <= n_; ++i) names_.push_back(fmt::format("sigma{}", i));
    } else {
      names_.insert(names_.end(), {"Ksal", "sigma"});
    }
  }
  const std::vector<double> ref = Flatten(reference, per_joint_);
  for (const auto& [name, b] : spec.bounds)
    if (std::find(names_.begin(), names_.end(), name) == names_.end())
      throw InputError(fmt::format("[tuning.bounds] {}: not a decision variable of {} (expected one of {})",
                                   name, ToString(kind_), fmt::join(names_, ", ")));
  for (int i = 0; i < size(); ++i) {
    const bool is_sigma = names_[i].rfind("sigma", 0) == 0;
    const bool log = spec.log_scale && !is_sigma;
    double lo, hi;
    if (auto it = spec.bounds.find(names_[i]); it != spec.bounds.end()) {
      lo = it->second.first;
      hi = it->second.second;
    } else if (is_sigma) {
      lo = 0.05;
      hi = 1.0;
    } else {
      const double r = ref[i] > 0 ? ref[i] : 1.0;
      lo = r / spec.bound_factor;
      hi = r * spec.bound_factor;
    }
    if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi) || lo < 0 || (log && lo <= 0) ||
        (is_sigma && (lo <= 0 || hi > 1)))
      throw InputError(fmt::format("[tuning.bounds] {} = [{}, {}]: expected 0 {} lo < hi{}", names_[i], lo, hi,
                                   log ? "<" : "<=", is_sigma ? " <= 1" : ""));
    log_.push_back(log);
    lo_.push_back(log ? FastLog10(lo) : lo);
    hi_.push_back(log ? FastLog10(hi) : hi);
  }
}

ControllerGains GainCodec::Decode(const double* x) const {
  const std::vector<double> v = GainValues(x);
  const int n = n_;
  PidGains p;
  p.kp.resize(n);
  p.kd.resize(n);
  p.ki.resize(n);
  for (int i = 0; i < n; ++i) {
    p.kp[i] = v[static_cast<size_t>(3 * i)];
    p.kd[i] = v[static_cast<size_t>(3 * i + 1)];
    p.ki[i] = v[static_cast<size_t>(3 * i + 2)];
  }
  if (kind_ == ControllerKind::kPid) return p;
  PidSmcGains s;
  s.pid = p;
  s.per_joint = per_joint_;
  const size_t o = static_cast<size_t>(3 * n);
  if (per_joint_) {
    s.k_sal.resize(n);
    s.sigma.resize(n);
    for (int i = 0; i < n; ++i) {
      s.k_sal[i] = v[o + static_cast<size_t>(i)];
      s.sigma[i] = v[o + static_cast<size_t>(n + i)];
    }
  } else {
    s.k_sal = JVec::Constant(n, v[o]);
    s.sigma = JVec::Constant(n, v[o + 1]);
  }
  return s;
}

std::vector<double> GainCodec::GainValues(const double* x) const {
  std::vector<double> v(names_.size());
  for (size_t i = 0; i < v.size(); ++i) v[i] = log_[i] ? FastExp10(x[i]) : x[i];
  return v;
}

std::vector<double> GainCodec::Encode(const ControllerGains& g) const {
  std::vector<double> v = Flatten(g, per_joint_);
  for (size_t i = 0; i < v.size(); ++i)
    if (log_[i]) v[i] = FastLog10(std::max(v[i], 1e-300));
  return v;
}

std::vector<double> GainCodec::EncodeClamped(const ControllerGains& g) const {
  std::vector<double> v = Encode(g);
  for (size_t i = 0; i < v.size(); ++i) v[i] = std::clamp(v[i], lo_[i], hi_[i]);
  return v;
}

}  // namespace armtune
