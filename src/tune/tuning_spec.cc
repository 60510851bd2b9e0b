#include "tune/tuning_spec.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include <fmt/format.h>

#include "common/error.h"
#include "common/parallel.h"

namespace armtune {

namespace {
constexpr std::string_view kNloptAlgorithms[] = {"GN_CRS2_LM", "GN_ISRES",  "GN_DIRECT_L",   "GN_ESCH",    "GN_MLSL_LDS",
                                                 "LN_BOBYQA",  "LN_SBPLX",  "LN_NELDERMEAD", "LN_COBYLA",  "AUGLAG"};
}  // namespace

std::span<const EnumName<Aggregate>> EnumNames(Aggregate) {
  static constexpr EnumName<Aggregate> kNames[] = {{Aggregate::kMean, "mean"}, {Aggregate::kWorst, "worst"}, {Aggregate::kCvar, "cvar"}};
  return kNames;
}

std::string_view ToString(Aggregate a) { return EnumToString(a); }

double AggregateOf(std::vector<double>& v, Aggregate a, double alpha) {
  if (v.size() == 1) return v[0];
  switch (a) {
    case Aggregate::kMean: {
      double s = 0;
      for (double x : v) s += x;
      return s / static_cast<double>(v.size());
    }
    case Aggregate::kWorst: return *std::max_element(v.begin(), v.end());
    case Aggregate::kCvar: {
      const auto n = static_cast<double>(v.size());
      const size_t m = std::clamp<size_t>(static_cast<size_t>(std::ceil((1.0 - alpha) * n - 1e-9)), 1, v.size());
      std::sort(v.begin(), v.end(), std::greater<>());
      double s = 0;
      for (size_t i = 0; i < m; ++i) s += v[i];
      return s / static_cast<double>(m);
    }
  }
  return 0;
}

std::string RobustSpec::Validate() const {
  if (draws < 0 || draws > 10'000) return fmt::format("draws = {} must lie in [0, 10000]", draws);
  if (!(alpha >= 0 && alpha < 1)) return fmt::format("alpha = {} must lie in [0, 1)", alpha);
  if (validate_draws < 1 || validate_draws > 1'000'000)
    return fmt::format("validate_draws = {} must lie in [1, 1e6]", validate_draws);
  if (draws == 0 && !include_nominal) return "include_nominal = false with draws = 0 leaves no training plant";
  for (double hz : sample_rates_hz)
    if (!(hz > 0) || hz > 1e6) return fmt::format("sample_rates_hz: {} must lie in (0, 1e6] Hz", hz);
  return {};
}

std::map<MetricKey, Limit> ToLimitTable(const std::vector<MetricLimit>& limits) {
  std::map<MetricKey, Limit> t;
  for (const MetricLimit& l : limits) t[l.metric] = {l.value, l.relative};
  return t;
}

std::vector<MetricLimit> FromLimitTable(const std::map<MetricKey, Limit>& table) {
  std::vector<MetricLimit> v;
  for (const auto& [m, l] : table) v.push_back({m, l.value, l.relative});
  return v;
}

std::string ValidateLimits(std::string_view key, const std::vector<MetricLimit>& limits) {
  for (const MetricLimit& l : limits)
    if (!std::isfinite(l.value) || l.value <= 0)
      return fmt::format("{}.{} = {} must be a limit > 0 (absolute, or a ratio such as \"1.0x\")", key,
                         ToString(l.metric), l.value);
  return {};
}

std::vector<std::string> NloptAlgorithmNames() { return {std::begin(kNloptAlgorithms), std::end(kNloptAlgorithms)}; }

std::span<const EnumName<OptimizerKind>> EnumNames(OptimizerKind) {
  static constexpr EnumName<OptimizerKind> kNames[] = {
      {OptimizerKind::kDefault, "default"}, {OptimizerKind::kCeres, "ceres"}, {OptimizerKind::kNlopt, "nlopt"}};
  return kNames;
}

std::optional<OptimizerName> ParseOptimizer(std::string_view name) {
  const size_t colon = name.find(':');
  OptimizerName o;
  if (!EnumFromString(name.substr(0, colon), &o.kind)) return std::nullopt;
  if (o.kind != OptimizerKind::kNlopt) return colon == std::string_view::npos ? std::optional(o) : std::nullopt;
  if (colon == std::string_view::npos) return std::nullopt;  // "nlopt" needs its algorithm
  o.nlopt_algorithm = std::string(name.substr(colon + 1));
  return o;
}

bool IsKnownOptimizer(std::string_view name) {
  const auto o = ParseOptimizer(name);
  if (!o) return false;
  if (o->kind != OptimizerKind::kNlopt) return true;
  for (std::string_view a : kNloptAlgorithms)
    if (o->nlopt_algorithm == a) return true;
  return false;
}

OptimizerName ParseOptimizerName(std::string_view name, std::string_view where) {
  if (!IsKnownOptimizer(name)) throw InputError(fmt::format("{} {}: expected {}", where, name, KnownOptimizersText()));
  return *ParseOptimizer(name);
}

std::string ToString(const OptimizerName& name) {
  return name.kind == OptimizerKind::kNlopt ? "nlopt:" + name.nlopt_algorithm : std::string(EnumToString(name.kind));
}

std::string KnownOptimizersText() {
  return fmt::format("default, ceres or nlopt:<ALGORITHM> with ALGORITHM one of {}", fmt::join(kNloptAlgorithms, ", "));
}

std::string TuningSpec::Validate() const {
  if (cost.empty()) return "cost = {} must name at least one metric = weight";
  for (const CostTerm& t : cost)
    if (!std::isfinite(t.weight) || t.weight < 0)
      return fmt::format("cost.{} = {} must be a weight >= 0", ToString(t.metric), t.weight);
  if (std::string e = ValidateLimits("constraints", constraints); !e.empty()) return e;
  if (!IsKnownOptimizer(optimizer))
    return fmt::format("optimizer = \"{}\" must be {}", optimizer, KnownOptimizersText());
  if (max_evals < 0 || max_evals > 100'000'000)
    return fmt::format("max_evals = {} must lie in [0, 1e8] (0 = the optimizer's default)", max_evals);
  if (threads < 0 || threads > kMaxThreads)
    return fmt::format("threads = {} must lie in [0, {}] (0 = all cores)", threads, kMaxThreads);
  if (restarts < 0 || restarts > 10'000) return fmt::format("restarts = {} must lie in [0, 10000]", restarts);
  if (!std::isfinite(bound_factor) || bound_factor <= 1 || bound_factor > 1e6)
    return fmt::format("bound_factor = {} must lie in (1, 1e6]", bound_factor);
  if (max_rhs_evals_per_candidate < 100 || max_rhs_evals_per_candidate > 1'000'000'000'000)
    return fmt::format("max_rhs_evals_per_candidate = {} must lie in [100, 1e12]", max_rhs_evals_per_candidate);
  for (const auto& [name, b] : bounds)
    if (!(b.first < b.second)) return fmt::format("bounds.{} = [{}, {}] must have lower < upper", name, b.first, b.second);
  return {};
}

}  // namespace armtune
