// The [controller] options: how the control law uses the reference and the
// nominal model (SPEC sections 9 and 11), and what the error integrals do
// while a drive saturates.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "common/name_value.h"
#include "common/vec.h"

namespace armtune {

// How the control law uses the reference and the nominal model ([controller]).
enum class Compensation { kNone, kGravity, kFull };
std::span<const EnumName<Compensation>> EnumNames(Compensation);
std::string_view ToString(Compensation c);

// SPEC section 11. The law: the paper's computed torque tau = B^(q)(f + ddq_d)
// + compensation, or independent joint control tau = f + compensation
// (+ B^(q) ddq_d with feedforward), f then in torque units.
enum class ControlLaw { kPaper, kJoint };
std::span<const EnumName<ControlLaw>> EnumNames(ControlLaw);
std::string_view ToString(ControlLaw c);
// What the error integrals do while the drive saturates.
enum class AntiWindup { kNone, kClamp, kBackCalculation };
std::span<const EnumName<AntiWindup>> EnumNames(AntiWindup);
std::string_view ToString(AntiWindup c);

struct ControlOptions {
  bool feedforward = true;                       // f += ddq_d
  Compensation compensation = Compensation::kNone;  // tau += G^ (gravity) or C^ + G^ (+ friction^) (full)
  // SPEC section 11; unset keys are the defaults (paper, none) and are not
  // written back, so a problem without them reads and dumps as before.
  std::optional<ControlLaw> law;
  std::optional<AntiWindup> antiwindup;
  std::optional<double> tracking_time_constant_s;  // Tt [s], > 0: required with back_calculation
  std::optional<JVec> integral_limit;              // |Ki x| bound per joint, > 0, the law's units

  ControlLaw control_law() const { return law.value_or(ControlLaw::kPaper); }
  AntiWindup anti_windup() const { return antiwindup.value_or(AntiWindup::kNone); }

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("feedforward", &feedforward));
    a->Visit(Field("compensation", &compensation));
    a->Visit(Field("law", &law));
    a->Visit(Field("antiwindup", &antiwindup));
    a->Visit(Field("tracking_time_constant", &tracking_time_constant_s));
    a->Visit(Field("integral_limit", &integral_limit));
  }
  bool operator==(const ControlOptions&) const = default;
  // Empty if valid, else a sentence beginning with the key at fault.
  std::string Validate() const;
};

}  // namespace armtune
