// ChainArm: a serial arm read from URDF (SPEC section 10), and ChainDynamics,
// the workspace that evaluates its equations of motion
//
//   B(q) ddq + C(q, dq) + G(q) = tau
//
// by armtune's fixed-size recursive algorithms (model/rigid_chain.h):
// Newton-Euler for C + G and B v, CRBA + Cholesky for forward dynamics and
// for B. Orocos KDL builds the chain; its general-purpose
// solvers (ChainDynParam, ChainIdSolver_RNE) stay callable, on an arm made
// by WithKdlSolvers(), as the tests' oracle and the benchmark's baseline.
//
// The URDF is read by urdfdom; the KDL chain is built here from its model
// (the ROS kdl_parser package would drag ROS in). The chain runs from the
// `base` link to the `tip` link. Its joints are the revolute and continuous
// joints on that path, in order, one KDL segment each: fixed joints fold
// into their links (a link fixed to the one before it adds its inertia to
// that segment, and its transform to the next joint's origin; links hanging
// off the path by fixed joints, a flange or a tool, fold in the same way),
// so KDL's recursions run over N segments, not over every link. Links hanging off the path by a
// moving joint (a gripper finger) are not part of the chain and are ignored.
// Gravity acts along -z of the base link.
//
// ChainArm is immutable and shared between threads. KDL is not: its
// solvers keep scratch state, and even KDL::Joint::pose caches the last
// angle in mutable members, so two threads evaluating one KDL::Chain race.
// Each ChainDynamics therefore owns a copy of the chain and its solvers
// (allocated once, when a run starts; its calls allocate nothing).
//
// KDL stays private to chain_arm.cc: this header declares the KDL parts
// only by name, so no layer above model/ compiles against KDL.
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/vec.h"
#include "model/drives.h"
#include "model/rigid_chain.h"

namespace armtune {

class ChainArm {
 public:
  // Reads `path` (a URDF file). Throws InputError naming the file and the
  // element at fault: an unreadable or malformed file, an unknown base or
  // tip link, no chain between them, a prismatic, floating or planar joint
  // on it, a joint that moves no link with inertial data, more than
  // kMaxJoints joints, or a mass matrix that is singular at q = 0.
  static ChainArm FromFile(const std::string& path, const std::string& base, const std::string& tip, double g);
  // The same from the file's text; `source` names it in messages.
  static ChainArm FromText(std::string_view xml, const std::string& source, const std::string& base,
                           const std::string& tip, double g);
  // The number of revolute and continuous joints from base to tip, or -1
  // if the text is not a URDF with such a path (no message: for a caller
  // that only asks whether the arm exceeds kMaxJoints).
  static int CountJoints(std::string_view xml, const std::string& base, const std::string& tip);

  int joints() const { return static_cast<int>(joint_names_.size()); }
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  // The link each joint moves (its body's frame is that link's frame).
  std::vector<std::string> link_names() const;
  const std::string& base_link() const { return base_; }
  const std::string& tip_link() const { return tip_; }
  double g() const { return g_; }
  // The mass [kg] moved by joint k alone: the links between joint k and the
  // next joint (k = 0..N-1).
  double body_mass(int k) const;

  // A copy whose body k has its mass and rotational inertia scaled by
  // scale[k] (centres of mass unchanged), with a point mass `payload_kg` at
  // the tip link's origin (SPEC section 8 for a URDF arm).
  ChainArm Perturbed(std::span<const double> scale, double payload_kg) const;
  // A copy whose bodies have these inertial parameters: 10 per body, m,
  // h = m c and the rotational inertia about the body's frame origin (xx,
  // xy, xz, yy, yz, zz), as RigidBody holds them. The recursions get them
  // exactly; KDL's chain (the oracle's solvers) gets the same body.
  ChainArm WithBodies(std::span<const double> inertial) const;

  // The joints' drives (SPEC section 11): damping and friction from the
  // URDF's <dynamics>, unless replaced; no armature unless given.
  const JointDrives& drives() const { return drives_; }
  // The joints' <limit effort> [N m] where > 0 (infinity elsewhere), or
  // empty when no joint on the chain has one: the drives' torque limits
  // when the problem sets no [actuators] torque_limit.
  const JVec& effort_limits() const { return effort_limits_; }
  // The joints' <limit lower upper velocity> (SPEC section 14's excitation):
  // [rad] and [rad/s]; -inf / +inf / +inf where the URDF gives none (a
  // continuous joint, a velocity of 0).
  const JVec& lower_limits() const { return lower_; }
  const JVec& upper_limits() const { return upper_; }
  const JVec& velocity_limits() const { return velocity_; }
  // A copy with these drives (each array empty or of N entries).
  ChainArm WithDrives(const JointDrives& drives) const;

  // The same arm, its dynamics evaluated by KDL's solvers instead of the
  // fixed-size recursions (the tests' oracle; the benchmark's baseline).
  ChainArm WithKdlSolvers() const;
  bool kdl_solvers() const { return kdl_solvers_; }
  // The chain as plain rigid-body data (what the fixed-size recursions read).
  const RigidChain& rigid() const { return *rigid_; }

 private:
  friend class ChainDynamics;
  struct Kdl;  // the KDL chain and the tip link's frame in the last segment's (chain_arm.cc)
  ChainArm() = default;
  void BuildRigid();  // rigid_ from kdl_
  std::shared_ptr<const Kdl> kdl_;
  std::shared_ptr<const RigidChain> rigid_;
  bool kdl_solvers_ = false;
  JointDrives drives_;
  JVec effort_limits_;
  JVec lower_, upper_, velocity_;
  std::vector<std::string> joint_names_;
  std::string base_, tip_;  // the links the chain runs between
  double g_ = 9.81;
};

// The URDF text `xml` (read from `source`) with the dynamics of an
// identified arm (SPEC section 14): on the chain from `base` to `tip`, the
// first link joint k moves gets body k's mass, centre of mass and inertia
// (bodies[k] = m, m c, I about the link frame's origin, as RigidBody holds
// them), the links folded into that body lose their own <inertial>, and
// joint k gets <dynamics damping friction>. Written by urdfdom's exporter:
// the file's comments and unknown elements are not kept. Throws InputError
// as ChainArm::FromText does.
std::string UrdfWithDynamics(std::string_view xml, const std::string& source, const std::string& base, const std::string& tip,
                             const std::vector<std::array<double, 10>>& bodies, const JVec& damping, const JVec& friction);

// Evaluates one ChainArm's dynamics. Not thread-safe: one per thread.
class ChainDynamics {
 public:
  explicit ChainDynamics(const ChainArm& arm);
  ~ChainDynamics();
  ChainDynamics(const ChainDynamics&) = delete;
  ChainDynamics& operator=(const ChainDynamics&) = delete;

  int joints() const { return n_; }
  const ChainArm& arm() const { return arm_; }
  // The arm's drives have damping or friction.
  bool friction() const { return friction_; }

  // Mass matrix B(q) [kg m^2].
  void MassMatrix(const JVec& q, JMat* b);
  // C(q, dq) + G(q) [N m], one Newton-Euler pass.
  void Bias(const JVec& q, const JVec& dq, JVec* c_plus_g);
  void Coriolis(const JVec& q, const JVec& dq, JVec* c);
  void Gravity(const JVec& q, JVec* g);
  // ddq solving B ddq = tau - C - G - F(dq), F the drives' friction torque
  // (B includes the armature).
  void ForwardDynamics(const JVec& q, const JVec& dq, const JVec& tau, JVec* ddq);
  // B(q) v: without forming B (Newton-Euler with zero rate and gravity), or,
  // with share_mass(true), from B, kept for ForwardDynamics at the same q.
  void MassTimes(const JVec& q, const JVec& v, JVec* out);
  // The controller's model torque B(q) f, B(q) f + G(q), or
  // B(q) f + C(q, dq) + G(q): one Newton-Euler pass.
  enum class Terms { kMass, kMassGravity, kMassBias };
  void ModelTorque(const JVec& q, const JVec& dq, const JVec& f, Terms terms, JVec* tau);
  // The same at npts points, structure of arrays (q[j][k]: joint j, point k;
  // dq is read only for kMassBias).
  void ModelTorqueBatch(const double* const q[], const double* const dq[], const double* const f[], Terms terms,
                        double* const tau[], int npts);
  // For a workspace that serves both the plant and the controller's model
  // (the same arm): the right-hand side then forms B(q), its Cholesky factor
  // and C + G once per state, for B^ f and for the forward dynamics (with
  // KDL's solvers, B once and C + G once with full compensation).
  void share_mass(bool on) { share_mass_ = on; }

  // 0.5 dq^T B dq [J] and the potential energy sum_i m_i g z_i of the
  // centres of mass [J] (z along the base's +z).
  double KineticEnergy(const JVec& q, const JVec& dq);
  double PotentialEnergy(const JVec& q);

 private:
  // b_ = B(q), unless it already holds B at this q.
  void EnsureMass(const JVec& q);

  // A shared workspace on the fixed-size recursions: B(q), its Cholesky
  // factor and C(q, dq) + G(q) at the state (sq_, sdq_), formed in one pass
  // over the joints' orientations the first time the right-hand side asks
  // for any of them at that state (the controller's B^ f, then the plant's
  // forward dynamics).
  void EnsureShared(const JVec& q, const JVec& dq);
  double sb_[kMaxJoints * kMaxJoints], sl_[kMaxJoints * kMaxJoints];  // B and L, column-major, n_ x n_
  double sinv_[kMaxJoints], sbias_[kMaxJoints], sq_[kMaxJoints], sdq_[kMaxJoints];
  bool s_valid_ = false;

  struct Workspace;  // this run's copy of the KDL chain, its solvers and arrays (chain_arm.cc)
  Workspace& KdlWork();  // made on first use: always with KDL's solvers, else for PotentialEnergy only
  const ChainArm& arm_;
  const RigidChain& rigid_;
  const bool kdl_;
  const bool friction_;  // the arm's drives have damping or friction
  int n_;
  std::unique_ptr<Workspace> w_;
  JMat b_;
  JVec b_at_;              // the q that b_ belongs to
  bool b_valid_ = false;
  JVec bias_, bias_q_, bias_dq_;  // the last C + G and its state (shared workspaces on KDL's solvers)
  bool bias_valid_ = false;
  bool share_mass_ = false;
};

}  // namespace armtune
