// Typed controller gains (paper eqs. 29-35, SPEC section 2). One value per joint.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "common/name_value.h"
#include "common/vec.h"

namespace armtune {

enum class ControllerKind { kPid, kPidSmc };

// "pid" or "pid-smc": the names used on the command line, in problem files
// ([gains.pid], [gains.pid-smc]) and in reports.
std::string_view ToString(ControllerKind kind);
bool ParseControllerKind(std::string_view text, ControllerKind* out);
std::span<const EnumName<ControllerKind>> EnumNames(ControllerKind);

// f_i = kp_i e_i - kd_i dq_i + ki_i x_i   (derivative acts on the measurement)
struct PidGains {
  Vec2 kp{0, 0};  // [1/s^2]   proportional, >= 0
  Vec2 kd{0, 0};  // [1/s]     derivative (on -dq), >= 0
  Vec2 ki{0, 0};  // [1/s^3]   integral, >= 0

  // [gains.pid] keys, all required.
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("kp", &kp).Required());
    a->Visit(Field("kd", &kd).Required());
    a->Visit(Field("ki", &ki).Required());
  }
  bool operator==(const PidGains&) const = default;
  // Empty if valid, else a sentence that begins with the gain's key.
  std::string Validate() const;
};

// s_i = PID surface above;  f_i = s_i + k_sal_i |s_i|^sigma_i sign(s_i)
struct PidSmcGains {
  PidGains pid;
  Vec2 k_sal{0, 0};        // switching gain [(rad/s^2)^(1-sigma)], >= 0
  Vec2 sigma{1, 1};        // switching exponent, in (0, 1]
  bool per_joint = false;  // false: k_sal and sigma were given as scalars (both joints equal)

  // [gains.pid-smc] keys, all required: kp, kd, ki, then k_sal and sigma
  // (each a number for both joints, or a per-joint pair).
  template <class Archive>
  void Serialize(Archive* a) {
    pid.Serialize(a);
    bool k_sal_scalar = !per_joint, sigma_scalar = !per_joint;
    a->Visit(Field("k_sal", &k_sal).Required().ScalarOr(&k_sal_scalar));
    a->Visit(Field("sigma", &sigma).Required().ScalarOr(&sigma_scalar));
    if constexpr (Archive::kReading) per_joint = !(k_sal_scalar && sigma_scalar);
  }
  bool operator==(const PidSmcGains&) const = default;
  std::string Validate() const;
};

using ControllerGains = std::variant<PidGains, PidSmcGains>;

inline ControllerKind KindOf(const ControllerGains& g) {
  return std::holds_alternative<PidGains>(g) ? ControllerKind::kPid : ControllerKind::kPidSmc;
}

}  // namespace armtune
