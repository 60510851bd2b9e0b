// The Newton-Euler regressor of a chain arm (SPEC section 14): the joint
// torques are linear in the arm's dynamic parameters,
//
//   tau = Y(q, dq, ddq) pi,
//
// pi = per moving body k its 10 inertial parameters, in body k's frame (the
// frame of the URDF link that joint k moves, at the joint axis):
//   m, hx, hy, hz (h = m c), Ixx, Ixy, Ixz, Iyy, Iyz, Izz (about the origin),
// then per joint its drive terms of SPEC section 11: the armature J, the
// viscous damping b and the Coulomb friction fc (the column of fc is
// tanh(dq / v_f), v_f fixed by the problem). Y is N x 13 N.
//
// The recursion is Atkeson, An and Hollerbach's (1986), in Featherstone's
// spatial notation (rigid_chain.h): body k's force is f_k = A(v_k, a_k) pi_k,
// linear in pi_k, and joint j's torque sums the axis component of every
// f_k, k >= j, carried to body j's frame. It runs on the same RigidChain
// data as the inverse dynamics, but in the URDF's link frames (not the
// axis-aligned frames the recursions use), so the parameters are the
// URDF's; the tests check Y pi against rigid::InverseDynamics on every
// shipped arm. It is written with Eigen's fixed-size types: it runs once per
// logged sample, not inside the integrator.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/drives.h"
#include "model/rigid_chain.h"

namespace armtune::ident {

inline constexpr int kBodyParams = 10;   // m, h (3), I (6)
inline constexpr int kDriveParams = 3;   // J, b, fc
// The parameter count of an N-joint arm: 13 N.
inline constexpr int ParamCount(int n) { return (kBodyParams + kDriveParams) * n; }
// Index layout: body k's parameter p at 10 k + p; joint k's J at 10 N + k,
// b at 11 N + k, fc at 12 N + k.
inline constexpr int BodyParam(int k, int p) { return kBodyParams * k + p; }
inline constexpr int ArmatureParam(int n, int k) { return kBodyParams * n + k; }
inline constexpr int DampingParam(int n, int k) { return (kBodyParams + 1) * n + k; }
inline constexpr int FrictionParam(int n, int k) { return (kBodyParams + 2) * n + k; }

// "m", "hx", ..., "Izz".
extern const std::array<const char*, kBodyParams> kBodyParamNames;

// The N x 13 N regressor at one state, written into y (which may be a block
// of a larger matrix).
void Regressor(const RigidChain& chain, double friction_velocity, const double* q, const double* dq, const double* ddq,
               Eigen::Ref<Eigen::MatrixXd> y);

// The arm's parameter vector pi (13 N) in the layout above.
Eigen::VectorXd ParametersOf(const RigidChain& chain, const JointDrives& drives);
// The same chain with the bodies' inertial parameters and the armature
// taken from pi (the geometry kept); the drives' damping and friction from
// pi are returned in *drives (friction_velocity kept from it).
RigidChain WithParameters(const RigidChain& chain, const Eigen::VectorXd& pi, JointDrives* drives);

// "<link>.m", ..., "<joint>.J", "<joint>.b", "<joint>.fc".
std::vector<std::string> ParameterNames(const std::vector<std::string>& link_names,
                                        const std::vector<std::string>& joint_names);

}  // namespace armtune::ident
