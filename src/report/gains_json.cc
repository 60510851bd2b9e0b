#include "report/gains_json.h"

#include <cmath>
#include <set>

#include <fmt/format.h>

#include "common/error.h"
#include "cost/metric_key.h"
#include "io/json_file.h"

namespace armtune {
namespace {

nlohmann::json V(const JVec& v, int n = -1) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < (n < 0 ? static_cast<int>(v.size()) : n); ++i) a.push_back(v[i]);
  return a;
}
nlohmann::json Opt(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
nlohmann::json Opt(double v) { return nlohmann::json(v); }

// One entry per joint (1..kMaxJoints; the caller checks the count against
// the arm's N), or a number (scalar_ok) that stands for every joint.
JVec ReadJointArray(const nlohmann::json& j, const char* key, std::string_view where, bool scalar_ok,
                    bool* was_scalar) {
  if (!j.contains(key)) throw InputError(fmt::format("{}: gains key \"{}\" is missing", where, key));
  const auto& v = j.at(key);
  auto bad = [&] {
    return InputError(fmt::format("{}: gains key \"{}\": expected {}an array of 1 to {} finite numbers (one per joint), got {}",
                                  where, key, scalar_ok ? "a number or " : "", kMaxJoints, ShowJson(v)));
  };
  if (scalar_ok && v.is_number()) {
    const double x = v.get<double>();
    if (!std::isfinite(x)) throw bad();
    *was_scalar = true;
    return JVec::Constant(1, x);
  }
  if (!v.is_array() || v.empty() || v.size() > static_cast<size_t>(kMaxJoints)) throw bad();
  JVec out(static_cast<Eigen::Index>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number()) throw bad();
    out[static_cast<Eigen::Index>(i)] = v[i].get<double>();
  }
  if (!out.allFinite()) throw bad();
  if (was_scalar) *was_scalar = false;
  return out;
}

}  // namespace

nlohmann::json GainsToJson(const ControllerGains& gains) {
  nlohmann::json j;
  const PidGains& pid = std::holds_alternative<PidGains>(gains) ? std::get<PidGains>(gains)
                                                                 : std::get<PidSmcGains>(gains).pid;
  j["kp"] = V(pid.kp);
  j["kd"] = V(pid.kd);
  j["ki"] = V(pid.ki);
  if (const auto* smc = std::get_if<PidSmcGains>(&gains)) {
    j["k_sal"] = smc->per_joint ? V(smc->k_sal) : nlohmann::json(smc->k_sal[0]);
    j["sigma"] = smc->per_joint ? V(smc->sigma) : nlohmann::json(smc->sigma[0]);
  }
  return j;
}

ControllerGains GainsFromJson(const nlohmann::json& j, ControllerKind kind, std::string_view where, int joints) {
  if (!j.is_object()) throw InputError(fmt::format("{}: gains must be a JSON object", where));
  std::set<std::string> allowed{"kp", "kd", "ki"};
  if (kind == ControllerKind::kPidSmc) allowed.insert({"k_sal", "sigma"});
  for (const auto& [k, v] : j.items())
    if (!allowed.count(k))
      throw InputError(fmt::format("{}: gains key \"{}\" is not a gain of controller {}", where, k,
                                   ToString(kind)));
  PidGains pid;
  pid.kp = ReadJointArray(j, "kp", where, false, nullptr);
  pid.kd = ReadJointArray(j, "kd", where, false, nullptr);
  pid.ki = ReadJointArray(j, "ki", where, false, nullptr);
  ControllerGains out = pid;
  if (kind == ControllerKind::kPidSmc) {
    PidSmcGains g;
    g.pid = pid;
    bool a = false, b = false;
    g.k_sal = ReadJointArray(j, "k_sal", where, true, &a);
    g.sigma = ReadJointArray(j, "sigma", where, true, &b);
    g.per_joint = !(a && b);
    // A number and an array: the number stands for every joint.
    g.Broadcast(g.pid.joints());
    out = g;
  }
  const std::string err = std::holds_alternative<PidGains>(out) ? std::get<PidGains>(out).Validate()
                                                                : std::get<PidSmcGains>(out).Validate();
  if (!err.empty()) throw InputError(fmt::format("{}: {}", where, err));
  const int n = joints >= 0 ? joints : JointsOf(out);
  if (std::string e = FitJoints(&out, n); !e.empty()) throw InputError(fmt::format("{}: {}", where, e));
  return out;
}

nlohmann::json FiniteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json MetricsToJson(const Metrics& m) {
  nlohmann::json j;
  const int n = m.joints;
  VisitMetricMembers([&](MetricKey key, auto scalar, auto... per_joint) {
    const std::string name(ToString(key));
    const bool undefined = !m.has_final_value && NeedsFinalValue(key);  // a sine has no final value
    j[name] = undefined ? nlohmann::json(nullptr) : Opt(m.*scalar);
    ([&](auto p) {
      nlohmann::json a = nlohmann::json::array();
      for (int i = 0; i < n; ++i) a.push_back(undefined ? nlohmann::json(nullptr) : Opt(JointValue(m.*p, i)));
      j[name + "_per_joint"] = a;
    }(per_joint), ...);
  });
  return j;
}

}  // namespace armtune
