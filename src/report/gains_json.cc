#include "report/gains_json.h"

#include <cmath>
#include <set>

#include <fmt/format.h>

#include "common/error.h"
#include "io/json_file.h"

namespace armtune {
namespace {

nlohmann::json V(const Vec2& v) { return nlohmann::json::array({v[0], v[1]}); }
nlohmann::json Opt(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

Vec2 ReadVec2(const nlohmann::json& j, const char* key, std::string_view where, bool scalar_ok,
              bool* was_scalar) {
  if (!j.contains(key)) throw InputError(fmt::format("{}: gains key \"{}\" is missing", where, key));
  const auto& v = j.at(key);
  auto bad = [&] {
    return InputError(fmt::format("{}: gains key \"{}\": expected {}an array of 2 finite numbers, got {}",
                                  where, key, scalar_ok ? "a number or " : "", ShowJson(v)));
  };
  if (scalar_ok && v.is_number()) {
    const double x = v.get<double>();
    if (!std::isfinite(x)) throw bad();
    *was_scalar = true;
    return {x, x};
  }
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) throw bad();
  Vec2 out(v[0].get<double>(), v[1].get<double>());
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

ControllerGains GainsFromJson(const nlohmann::json& j, ControllerKind kind, std::string_view where) {
  if (!j.is_object()) throw InputError(fmt::format("{}: gains must be a JSON object", where));
  std::set<std::string> allowed{"kp", "kd", "ki"};
  if (kind == ControllerKind::kPidSmc) allowed.insert({"k_sal", "sigma"});
  for (const auto& [k, v] : j.items())
    if (!allowed.count(k))
      throw InputError(fmt::format("{}: gains key \"{}\" is not a gain of controller {}", where, k,
                                   ToString(kind)));
  PidGains pid;
  pid.kp = ReadVec2(j, "kp", where, false, nullptr);
  pid.kd = ReadVec2(j, "kd", where, false, nullptr);
  pid.ki = ReadVec2(j, "ki", where, false, nullptr);
  ControllerGains out = pid;
  if (kind == ControllerKind::kPidSmc) {
    PidSmcGains g;
    g.pid = pid;
    bool a = false, b = false;
    g.k_sal = ReadVec2(j, "k_sal", where, true, &a);
    g.sigma = ReadVec2(j, "sigma", where, true, &b);
    g.per_joint = !(a && b);
    out = g;
  }
  const std::string err = std::holds_alternative<PidGains>(out) ? std::get<PidGains>(out).Validate()
                                                                : std::get<PidSmcGains>(out).Validate();
  if (!err.empty()) throw InputError(fmt::format("{}: {}", where, err));
  return out;
}

nlohmann::json FiniteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json MetricsToJson(const Metrics& m) {
  nlohmann::json j;
  j["ise"] = m.ise;
  j["ise_per_joint"] = V(m.ise_per_joint);
  j["iae"] = m.iae;
  j["itae"] = m.itae;
  j["settling_time"] = Opt(m.settling_time);
  j["settling_time_per_joint"] = {Opt(m.settling_time_per_joint[0]), Opt(m.settling_time_per_joint[1])};
  if (m.has_final_value) {
    j["overshoot_pct"] = m.overshoot_pct;
    j["overshoot_pct_per_joint"] = V(m.overshoot_pct_per_joint);
  } else {  // sine reference: no final value to overshoot
    j["overshoot_pct"] = nullptr;
    j["overshoot_pct_per_joint"] = {nullptr, nullptr};
  }
  j["peak_torque"] = m.peak_torque;
  j["peak_torque_per_joint"] = V(m.peak_torque_per_joint);
  j["chattering_tv"] = m.chattering_tv;
  j["control_energy"] = m.control_energy;
  j["max_error"] = m.max_error;
  j["rms_error"] = m.rms_error;
  return j;
}

}  // namespace armtune
