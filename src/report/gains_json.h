// JSON forms of gains and metrics, shared by every command and report.
//
// Gains: the keys of a [gains.*] table: {"kp":[a,b], "kd":[..], "ki":[..]}
// plus "k_sal" and "sigma" for pid-smc (numbers, or [N] arrays when per joint).
// Metrics: the keys of SPEC section 4; an unset settling time is null.
#pragma once

#include <string_view>

#include <nlohmann/json.hpp>

#include "control/gains.h"
#include "cost/metrics.h"

namespace armtune {

nlohmann::json GainsToJson(const ControllerGains& gains);
// Reads gains of `kind` from an object with exactly the keys of that
// controller's [gains.*] table. Throws InputError("<where>: ...") naming the
// key and what was expected.
// joints >= 0: every per-joint array must have that many entries (the arm's N).
ControllerGains GainsFromJson(const nlohmann::json& j, ControllerKind kind, std::string_view where, int joints = -1);

nlohmann::json MetricsToJson(const Metrics& m);

// v as a JSON number, or null when it is not finite (JSON has no inf/NaN).
nlohmann::json FiniteOrNull(double v);

}  // namespace armtune
