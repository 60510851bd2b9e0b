#include "control/control_options.h"

#include <cmath>

#include <fmt/format.h>

namespace armtune {

std::span<const EnumName<Compensation>> EnumNames(Compensation) {
  static constexpr EnumName<Compensation> kNames[] = {
      {Compensation::kNone, "none"}, {Compensation::kGravity, "gravity"}, {Compensation::kFull, "full"}};
  return kNames;
}
std::string_view ToString(Compensation c) { return EnumToString(c); }

std::span<const EnumName<ControlLaw>> EnumNames(ControlLaw) {
  static constexpr EnumName<ControlLaw> kNames[] = {{ControlLaw::kPaper, "paper"}, {ControlLaw::kJoint, "joint"}};
  return kNames;
}
std::string_view ToString(ControlLaw c) { return EnumToString(c); }

std::span<const EnumName<AntiWindup>> EnumNames(AntiWindup) {
  static constexpr EnumName<AntiWindup> kNames[] = {
      {AntiWindup::kNone, "none"}, {AntiWindup::kClamp, "clamp"}, {AntiWindup::kBackCalculation, "back_calculation"}};
  return kNames;
}
std::string_view ToString(AntiWindup c) { return EnumToString(c); }

std::string ControlOptions::Validate() const {
  if (tracking_time_constant_s && (!std::isfinite(*tracking_time_constant_s) || *tracking_time_constant_s <= 0))
    return fmt::format("tracking_time_constant = {} must be a finite time > 0 s", *tracking_time_constant_s);
  if (anti_windup() == AntiWindup::kBackCalculation && !tracking_time_constant_s)
    return "tracking_time_constant is required with antiwindup = \"back_calculation\" (the time constant Tt [s] of "
           "dx/dt = e + delta_f / (Ki Tt))";
  if (integral_limit)
    for (int i = 0; i < integral_limit->size(); ++i)
      if (!std::isfinite((*integral_limit)[i]) || (*integral_limit)[i] <= 0)
        return fmt::format("integral_limit[{}] = {} must be finite and > 0", i + 1, (*integral_limit)[i]);
  return {};
}

}  // namespace armtune
