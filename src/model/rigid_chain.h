// RigidChain: a serial chain of rigid bodies on revolute joints, as plain
// fixed-size Eigen data, and the recursive algorithms of rigid-body dynamics
// on it (Featherstone, "Rigid Body Dynamics Algorithms", 2008, ch. 5-7):
//
//   InverseDynamics   recursive Newton-Euler: tau = B(q) ddq + C(q, dq) + G(q)
//                     with any of dq, ddq, gravity zero, so one pass gives
//                     C + G, G, B v, or B f + C + G for the controller
//   ForwardDynamics   ddq = B^-1 (tau - C - G): CRBA + Newton-Euler + armtune's
//                     Cholesky, the faster than the articulated-body
//                     algorithm at every N measured (rigid_chain.cc), which
//                     stays callable (ForwardDynamicsAba)
//   MassMatrix        B(q) by the composite-rigid-body algorithm
//
// Every function is a template on the joint count N (1..kMaxJoints),
// explicitly instantiated in rigid_chain.cc (each in AVX-512, AVX2 + FMA and
// baseline variants picked at load time), works on stack arrays of fixed
// size, and allocates nothing.
//
// Why written by hand: Orocos KDL reads the chain for us, and its solvers
// remain the tests' oracle and the benchmark's baseline, but they work on
// dynamically sized arrays through general frames: measured side by side
// (BM_EvaluateUrdf*, BM_EvaluateUrdfKdl*, medians of 5), one PUMA 560
// evaluation takes 58.4 ms on KDL's solvers and 10.7 ms here, the Panda
// 56.8 ms and 10.2 ms. Pinocchio, the library that does this best, is not
// packaged for Debian 12.
//
// Conventions (Featherstone's): body i's frame is at the axis of joint i.
// Its pose in body i-1's frame (the base's for i = 0) is
//   R_i(q_i) = R0_i Rot(axis_i, q_i),  p_i = p0_i,
// axis_i a unit vector in body i's frame (Prepare re-expresses each body
// in a frame whose z axis is axis_i; the algorithms work in those frames).
// Spatial motion vectors are
// (angular; linear), forces (moment; force). Gravity is g along -z of the
// base. The body's inertia is held about its frame's origin: mass m,
// first moment h = m c, rotational inertia I_o.
#pragma once

#include <array>

#include <Eigen/Core>

#include "common/lanes.h"
#include "common/vec.h"

namespace armtune {

struct RigidBody {
  Eigen::Matrix3d r0 = Eigen::Matrix3d::Identity();  // joint frame at q = 0, in the previous body's frame
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // in this body's frame, unit
  double m = 0;                                      // mass [kg]
  Eigen::Vector3d h = Eigen::Vector3d::Zero();       // m c [kg m], c the centre of mass in this frame
  Eigen::Matrix3d i_o = Eigen::Matrix3d::Zero();     // rotational inertia about the origin [kg m^2]
  // The joint's armature J (reflected rotor inertia) [kg m^2]: it adds J to
  // B's diagonal entry i, so J ddq_i to tau_i (SPEC section 11).
  double armature = 0;
};

namespace rigid {
// The recursions' own copy of a body, in plain doubles (rigid_chain.cc says
// why; T = Lane4 holds four bodies, one per lane): row-major 3 x 3 matrices
// and 3-vectors, in a frame whose z axis is the joint's axis
// (RigidChain::Prepare), so there is no axis to store.
template <class T>
struct M3T {
  T m[9];
  T operator()(int i, int j) const { return m[3 * i + j]; }
};
template <class T>
struct V3T {
  T x, y, z;
};
// T = double; the lanes (sim/chain_lanes.h) hold one body per lane of a Lane4.
template <class T>
struct PackedBodyT {
  M3T<T> r0, i_o;
  V3T<T> p0, h;
  T m;
  T armature;  // J of the joint's drive [kg m^2] (SPEC section 11)
};
using M3 = M3T<double>;
using V3 = V3T<double>;
using PackedBody = PackedBodyT<double>;
}  // namespace rigid

struct JointDrives;

struct RigidChain {
  int n = 0;
  double g = 9.81;
  std::array<RigidBody, kMaxJoints> body{};
  // Normalises the axes and fills the derived members and `packed`; call
  // once after setting the bodies, before any algorithm below.
  void Prepare();
  std::array<rigid::PackedBody, kMaxJoints> packed{};
  bool has_armature = false;  // set by Prepare: some joint's armature is > 0
};

namespace rigid {

// Up to kLanes chains of the same joint count side by side, one per lane of
// common/lanes.h (robust training and validation run one controller on
// several plants; sim/simulator.cc advances them together). The lanes run
// the very template bodies of the scalar recursions, operation for
// operation, so lane k's numbers are chain k's alone, bit for bit.
struct ChainLanes {
  int n = 0;
  Lane4 g{};
  bool has_armature = false;
  std::array<PackedBodyT<Lane4>, kMaxJoints> packed{};
  // The drives' friction (model/drives.h) where a lane's arm has some.
  bool any_friction = false;
  LaneMask4 friction{};
  Lane4 v_f{};
  std::array<Lane4, kMaxJoints> damping{}, coulomb{};
  // Chains chains[0..count) with their drives (count in 1..kLanes, the same
  // n and g); a lane without a chain repeats chain 0.
  static ChainLanes Of(const RigidChain* const* chains, const JointDrives* const* drives, int count);
};
// ChainDynamics::ForwardDynamics in lanes, the drives' friction included
// (B ddq = tau - C - G - F(dq)): ddq[i][k] for chain k at q[i][k], dq[i][k],
// tau[i][k] (joint i, lane k; i < c.n).
void ForwardDynamicsLanes(const ChainLanes& c, const double (*q)[kLanes], const double (*dq)[kLanes],
                          const double (*tau)[kLanes], double (*ddq)[kLanes]);

// tau = B(q) ddq + C(q, dq) + G(q). dq or ddq may be null (zero); with
// `gravity` false, G is left out.
template <int N>
void InverseDynamics(const RigidChain& c, const double* q, const double* dq, const double* ddq, bool gravity,
                     double* tau);
// ddq with B(q) ddq = tau - C(q, dq) - G(q).
template <int N>
void ForwardDynamics(const RigidChain& c, const double* q, const double* dq, const double* tau, double* ddq);
// B(q), column-major N x N.
template <int N>
void MassMatrix(const RigidChain& c, const double* q, double* b);
// B(q) and C(q, dq) + G(q) together (the orientations computed once).
template <int N>
void MassMatrixAndBias(const RigidChain& c, const double* q, const double* dq, double* b, double* bias);
// ForwardDynamics by CRBA + RNEA + Cholesky (what ForwardDynamics runs).
template <int N>
void ForwardDynamicsCrba(const RigidChain& c, const double* q, const double* dq, const double* tau, double* ddq);
// The articulated-body algorithm (the tests' and the benchmark's other method).
template <int N>
void ForwardDynamicsAba(const RigidChain& c, const double* q, const double* dq, const double* tau, double* ddq);

// InverseDynamics at npts points at once, structure of arrays: q[j][k] is
// joint j at point k (dq may be null, ddq may be null). Vectorized over the
// points; the same numbers as point by point to rounding (FMA contraction
// in the vector clones may change the last bit).
void InverseDynamicsBatch(const RigidChain& c, const double* const q[], const double* const dq[],
                          const double* const ddq[], bool gravity, double* const tau[], int npts);

// The same, dispatched on c.n (one switch; for callers that hold a JVec).
void InverseDynamics(const RigidChain& c, const JVec& q, const JVec* dq, const JVec* ddq, bool gravity, JVec* tau);
void ForwardDynamics(const RigidChain& c, const JVec& q, const JVec& dq, const JVec& tau, JVec* ddq);
void ForwardDynamicsCrba(const RigidChain& c, const JVec& q, const JVec& dq, const JVec& tau, JVec* ddq);
// The articulated-body algorithm for any N (the benchmark's and the tests'
// other method).
void ForwardDynamicsAba(const RigidChain& c, const JVec& q, const JVec& dq, const JVec& tau, JVec* ddq);
void MassMatrix(const RigidChain& c, const JVec& q, JMat* b);
// b column-major c.n x c.n.
void MassMatrixAndBias(const RigidChain& c, const double* q, const double* dq, double* b, double* bias);
// x = b^-1 rhs by a Cholesky factorisation of the symmetric positive definite
// b, on Eigen's fixed-size LLT of its size (a third of the dynamic-size one's
// instructions). The KDL path's solve, and the oracle of the one below.
void SolveSpd(const JMat& b, const JVec& rhs, JVec* x);

// B = L L^T of a symmetric positive definite N x N matrix b (column-major;
// only its lower triangle is read), written as armtune's own fixed-size loops:
// l receives L column-major (lower triangle), inv_diag 1 / L_ii. A matrix that
// is not positive definite gives NaN (the integrator then stops the run as
// diverged). Why not Eigen's LLT: measured with callgrind on one PUMA 560
// evaluation, Eigen's fixed-size 6 x 6 factorisation and its two triangular
// solves took 1 300 instructions per right-hand side, these loops (fully
// unrolled, multiplying by the stored inverse diagonal) about 300; the tests
// keep Eigen's LLT as the oracle.
template <int N>
void CholeskyFactor(const double* b, double* l, double* inv_diag);
// x = (L L^T)^-1 rhs from CholeskyFactor's output (x may alias rhs).
template <int N>
void CholeskySolve(const double* l, const double* inv_diag, const double* rhs, double* x);
// The same, dispatched on n (1..kMaxJoints).
void CholeskyFactor(int n, const double* b, double* l, double* inv_diag);
void CholeskySolve(int n, const double* l, const double* inv_diag, const double* rhs, double* x);

}  // namespace rigid
}  // namespace armtune
