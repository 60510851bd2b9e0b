#include "model/two_link_arm.h"

#include <cmath>
#include <tuple>

#include <fmt/format.h>

#include "common/error.h"
#include "common/fast_math.h"

namespace armtune {

std::string_view ToString(DynamicsModel model) { return EnumToString(model); }
bool ParseDynamicsModel(std::string_view text, DynamicsModel* out) { return EnumFromString(text, out); }

std::span<const EnumName<DynamicsModel>> EnumNames(DynamicsModel) {
  static constexpr EnumName<DynamicsModel> kNames[] = {{DynamicsModel::kLagrange, "lagrange"},
                                                       {DynamicsModel::kPaperPrinted, "paper-printed"}};
  return kNames;
}

std::string ArmParams::ValidateDrives() const {
  for (auto [key, v, unit] : {std::tuple{"armature", &armature, "kg m^2"}, std::tuple{"damping", &damping, "N m s/rad"},
                              std::tuple{"friction", &friction, "N m"}})
    if (*v)
      for (int i = 0; i < (*v)->size(); ++i)
        if (!std::isfinite((**v)[i]) || (**v)[i] < 0)
          return fmt::format("{}[{}] = {} must be finite and >= 0 {}", key, i + 1, (**v)[i], unit);
  if (friction_velocity && (!std::isfinite(*friction_velocity) || *friction_velocity <= 0))
    return fmt::format("friction_velocity = {} must be a finite rate > 0 rad/s", *friction_velocity);
  return {};
}

JointDrives ArmParams::Drives(const JointDrives& from) const {
  JointDrives d = from;
  if (armature) d.armature = *armature;
  if (damping) d.damping = *damping;
  if (friction) d.friction = *friction;
  if (friction_velocity) d.friction_velocity = *friction_velocity;
  return d;
}

std::string ArmParams::Validate() const {
  if (std::string e = ValidateDrives(); !e.empty()) return e;
  if (urdf) {
    if (urdf->empty()) return "urdf = \"\" must name a URDF file";
    if (!base || base->empty()) return "base is required with urdf: the name of the link the arm is mounted on";
    if (!tip || tip->empty()) return "tip is required with urdf: the name of the arm's last link";
    if (!std::isfinite(g) || g < 0) return fmt::format("g = {} must be finite and >= 0", g);
    return {};
  }
  if (base) return "base is read only with urdf (the built-in arm has no links to name)";
  if (tip) return "tip is read only with urdf (the built-in arm has no links to name)";
  for (int i = 0; i < 2; ++i) {
    if (!std::isfinite(m[i]) || m[i] <= 0)
      return fmt::format("m[{}] = {} must be a finite mass > 0 kg", i + 1, m[i]);
    if (!std::isfinite(l[i]) || l[i] <= 0)
      return fmt::format("l[{}] = {} must be a finite length > 0 m", i + 1, l[i]);
  }
  if (!std::isfinite(g) || g < 0) return fmt::format("g = {} must be finite and >= 0", g);
  return {};
}

ArmTrig ArmTrig::Of(const Vec2& q) {
  ArmTrig t;
  two_link::Trig(q[0], q[1], &t.s1, &t.c1, &t.s2, &t.c2, &t.s12);
  return t;
}

TwoLinkArm::TwoLinkArm(const ArmParams& params) : p_(params), drives_(params.Drives()) {
  if (std::string err = p_.Validate(); !err.empty()) throw InputError(err);
  const double m1 = p_.m[0], m2 = p_.m[1], l1 = p_.l[0], l2 = p_.l[1];
  // The armature adds to the diagonal of B only (adding 0 changes no bit).
  k_.b11_const = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + drives_.armature_at(0);
  k_.b22 = m2 * l2 * l2;
  k_.b22_diag = k_.b22 + drives_.armature_at(1);
  has_friction_ = drives_.has_friction();
  k_.m2l1l2 = m2 * l1 * l2;
  k_.g1 = (m1 + m2) * p_.g * l1;
  k_.g2 = m2 * p_.g * l2;
}

Mat2 TwoLinkArm::MassMatrixFromCos(double c2) const {
  Mat2 b;
  two_link::Mass(k_, c2, &b(0, 0), &b(0, 1), &b(1, 1));
  b(1, 0) = b(0, 1);
  return b;
}

Vec2 TwoLinkArm::CoriolisTerm(const ArmTrig& trig, const Vec2& dq) const {
  const double h = k_.m2l1l2 * trig.s2;
  const double c1 = -h * (2.0 * dq[0] * dq[1] + dq[1] * dq[1]);
  const double c2 = p_.model == DynamicsModel::kLagrange ? h * dq[0] * dq[0] : -h * dq[0] * dq[1];
  return {c1, c2};
}

Vec2 TwoLinkArm::GravityTerm(const ArmTrig& trig) const {
  return {-k_.g1 * trig.s1 - k_.g2 * trig.s12, -k_.g2 * trig.s12};
}

template <bool kFriction>
Vec2 TwoLinkArm::ForwardDynamicsOf(const ArmTrig& trig, const Vec2& dq, const Vec2& tau) const {
  double r0, r1, ddq0, ddq1;
  two_link::RigidResidual(k_, lagrange(), trig.s1, trig.s2, trig.s12, dq[0], dq[1], tau[0], tau[1], &r0, &r1);
  if constexpr (kFriction) {
    r0 -= drives_.FrictionTorque(0, dq[0]);
    r1 -= drives_.FrictionTorque(1, dq[1]);
  }
  two_link::Solve(k_, trig.c2, r0, r1, &ddq0, &ddq1);
  return {ddq0, ddq1};
}
template Vec2 TwoLinkArm::ForwardDynamicsOf<false>(const ArmTrig&, const Vec2&, const Vec2&) const;
template Vec2 TwoLinkArm::ForwardDynamicsOf<true>(const ArmTrig&, const Vec2&, const Vec2&) const;

Vec2 TwoLinkArm::ForwardDynamics(const ArmTrig& trig, const Vec2& dq, const Vec2& tau) const {
  return has_friction_ ? ForwardDynamicsOf<true>(trig, dq, tau) : ForwardDynamicsOf<false>(trig, dq, tau);
}

Vec2 TwoLinkArm::InverseDynamics(const Vec2& q, const Vec2& dq, const Vec2& ddq) const {
  Vec2 tau = MassMatrix(q) * ddq + CoriolisTerm(q, dq) + GravityTerm(q);
  if (has_friction_) tau += drives_.FrictionTorque(dq);
  return tau;
}

double TwoLinkArm::KineticEnergy(const Vec2& q, const Vec2& dq) const {
  return 0.5 * dq.dot(MassMatrix(q) * dq);
}

double TwoLinkArm::PotentialEnergy(const Vec2& q) const {
  const double y1 = p_.l[0] * std::cos(q[0]);
  const double y2 = y1 + p_.l[1] * std::cos(q[0] + q[1]);
  return p_.g * (p_.m[0] * y1 + p_.m[1] * y2);
}

}  // namespace armtune
