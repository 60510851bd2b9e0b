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
  JVec kp = JVec::Zero(2);  // [1/s^2]   proportional, >= 0
  JVec kd = JVec::Zero(2);  // [1/s]     derivative (on -dq), >= 0
  JVec ki = JVec::Zero(2);  // [1/s^3]   integral, >= 0

  // [gains.pid] keys, all required.
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("kp", &kp).Required());
    a->Visit(Field("kd", &kd).Required());
    a->Visit(Field("ki", &ki).Required());
  }
  bool operator==(const PidGains&) const = default;
  template <class Ar>
  friend void Wire(Ar& ar, PidGains& g) {
    ar(g.kp, g.kd, g.ki);
  }
  // Empty if valid, else a sentence that begins with the gain's key.
  std::string Validate() const;
  int joints() const { return static_cast<int>(kp.size()); }
  // Empty if every array has n entries, else a sentence naming the key and n.
  std::string CheckJoints(int n) const;
};

// s_i = PID surface above;  f_i = s_i + k_sal_i |s_i|^sigma_i sign(s_i)
struct PidSmcGains {
  PidGains pid;
  JVec k_sal = JVec::Zero(2);    // switching gain [(rad/s^2)^(1-sigma)], >= 0
  JVec sigma = JVec::Ones(2);    // switching exponent, in (0, 1]
  bool per_joint = false;  // false: k_sal and sigma were given as scalars (every joint equal)

  // [gains.pid-smc] keys, all required: kp, kd, ki, then k_sal and sigma
  // (each a number for every joint, or one per joint). A number reads as
  // one entry; Broadcast(N) repeats it once the arm's N is known.
  template <class Archive>
  void Serialize(Archive* a) {
    pid.Serialize(a);
    bool k_sal_scalar = !per_joint, sigma_scalar = !per_joint;
    a->Visit(Field("k_sal", &k_sal).Required().ScalarOr(&k_sal_scalar));
    a->Visit(Field("sigma", &sigma).Required().ScalarOr(&sigma_scalar));
    if constexpr (Archive::kReading) per_joint = !(k_sal_scalar && sigma_scalar);
  }
  bool operator==(const PidSmcGains&) const = default;
  template <class Ar>
  friend void Wire(Ar& ar, PidSmcGains& g) {
    ar(g.pid, g.k_sal, g.sigma, g.per_joint);
  }
  std::string Validate() const;
  int joints() const { return pid.joints(); }
  std::string CheckJoints(int n) const;
  // Scalars (per_joint = false) repeated to n joints.
  void Broadcast(int n);
};

using ControllerGains = std::variant<PidGains, PidSmcGains>;
// Between the ranks of an MPI job (common/wire.h).
template <class Ar>
void Wire(Ar& ar, ControllerGains& g) {
  int which = static_cast<int>(g.index());
  ar(which);
  if constexpr (Ar::kReading) {
    if (which == 0) g = PidGains{};
    else g = PidSmcGains{};
  }
  std::visit([&](auto& v) { ar(v); }, g);
}

// Repeats scalar k_sal and sigma to n joints, then checks every array has n
// entries: empty, or a sentence naming the key and n.
std::string FitJoints(ControllerGains* g, int n);
int JointsOf(const ControllerGains& g);

inline ControllerKind KindOf(const ControllerGains& g) {
  return std::holds_alternative<PidGains>(g) ? ControllerKind::kPid : ControllerKind::kPidSmc;
}

}  // namespace armtune
