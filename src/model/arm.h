// Arm: the one value every layer above model/ holds for "the arm": the
// built-in two-link arm of the paper (TwoLinkArm, closed-form Vec2
// equations) or a serial arm read from URDF (ChainArm, any N up to
// kMaxJoints). It answers what the layers ask of an arm, whatever its kind:
// joint count and names, a one-line description, the plant k of an
// uncertainty stream, the payload bound and the tolerances a draw applies.
//
// Arm is immutable and cheap to copy (a chain is shared, never copied), so
// a RunCase, a controller and every plant of a robust set hold one by value.
// Which kind it is matters in two places only: here, and the one dispatch in
// sim/simulator.cc that picks the plant policy (two_link() / chain()).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/arm_params.h"
#include "model/drives.h"
#include "model/two_link_arm.h"
#include "model/uncertainty.h"

namespace armtune {

class ChainArm;

class Arm {
 public:
  // The built-in arm; throws InputError if params.Validate() reports a problem.
  explicit Arm(const ArmParams& params) : v_(TwoLinkArm(params)) {}
  Arm(const TwoLinkArm& arm) : v_(arm) {}  // NOLINT: a TwoLinkArm is an Arm
  // A URDF chain; `source` names its file in descriptions (the problem's
  // urdf key as written).
  Arm(std::shared_ptr<const ChainArm> chain, std::string source);

  int joints() const;
  // The URDF's joint names, or "joint1", "joint2".
  std::vector<std::string> joint_names() const;
  // For reports: "URDF arm `arms/puma560.urdf` (6 joints: ...)" or
  // "built-in two-link arm, m = [1, 1] kg, l = [1, 1] m, Coriolis: lagrange".
  std::string Describe() const;
  // Shorter, for titles and the console: "URDF arms/puma560.urdf (6
  // joints)" or "model lagrange".
  std::string Label() const;
  // A URDF arm's file as the problem names it; null for the built-in arm.
  const std::string* urdf_file() const;
  // The keys a report adds beside "model" to name the arm: none for the
  // built-in arm; for a URDF arm "urdf" (its file) and, as each report has
  // them, "joints" (kFileAndJoints: simulate --json) or "urdf" as an object
  // of file, base, tip, joints and joint_names (kChain: a tune report).
  enum class ReportKeys { kFile, kFileAndJoints, kChain };
  nlohmann::json IdentityKeys(ReportKeys style) const;
  // What a problem's own gains are called: "paper" for the built-in arm (the
  // paper's Table I), "reference" for a URDF arm.
  std::string reference_label() const;
  // The name reports give the dynamics: "lagrange", "paper-printed", "urdf".
  std::string dynamics_name() const;

  // The built-in arm, or null; a URDF chain, or null. Only the simulator's
  // dispatch and the controller's nominal-model policy look inside.
  const TwoLinkArm* two_link() const { return std::get_if<TwoLinkArm>(&v_); }
  const ChainArm* chain() const;
  // Whether a and b are one model object (a chain shared by plant and
  // nominal model: the simulator then forms B(q) once per right-hand side).
  bool SameObject(const Arm& other) const;

  // The built-in arm with the Coriolis term of `model` (the misprinted
  // eq. 16 is a variant of the paper's equations only). Throws InputError,
  // naming `who` (the flag or scenario that asked), for a URDF arm.
  Arm WithDynamicsModel(DynamicsModel model, const std::string& who) const;
  // A URDF arm evaluated by Orocos KDL's solvers instead of the fixed-size
  // recursions (the benchmark's baseline; the same numbers to 1e-12). The
  // built-in arm is returned as it is.
  Arm WithKdlSolvers() const;

  // The drives (SPEC section 11): armature, damping, friction. B(q) of the
  // model includes the armature; the plant's forward dynamics subtracts the
  // friction torque.
  const JointDrives& drives() const;
  // The same arm with other drives (each array empty or of N entries).
  Arm WithDrives(const JointDrives& drives) const;

  // SPEC section 8. The payload bound [kg] a draw uses: payload_max, or by
  // default 0.2 x the mass the last joint moves.
  double PayloadMax(const UncertaintySpec& u) const;
  // The relative length tolerance a draw applies: length_tolerance for the
  // built-in arm; 0 for a URDF arm, whose geometry is taken as exact.
  double LengthTolerance(const UncertaintySpec& u) const;
  // What a draw changes, for reports ("plant masses and lengths x ..."), and
  // the same in brief ("masses and lengths x U(1 ± 0.2/0.2), payload up to
  // 0.2 kg").
  std::string DescribeDraw(const UncertaintySpec& u) const;
  std::string DrawBounds(const UncertaintySpec& u) const;
  // Plant k of a stream: a pure function of (u, seed, stream, k).
  Arm Perturbed(const UncertaintySpec& u, std::uint64_t seed, PlantStream stream, long k) const;

 private:
  std::string DescribeDrawFriction(const UncertaintySpec& u) const;
  std::string DescribeIdentified(const UncertaintySpec& u) const;  // [uncertainty] identified's draws  // "" or ", joint damping and friction x ..."
  std::variant<TwoLinkArm, std::shared_ptr<const ChainArm>> v_;
  std::string source_;  // a chain's file, as the problem names it
};

}  // namespace armtune
