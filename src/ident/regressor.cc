#include "ident/regressor.h"

#include <stdexcept>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "common/fast_math.h"

namespace armtune::ident {

const std::array<const char*, kBodyParams> kBodyParamNames = {"m",   "hx",  "hy",  "hz",  "Ixx",
                                                              "Ixy", "Ixz", "Iyy", "Iyz", "Izz"};

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Block = Eigen::Matrix<double, 6, kBodyParams>;  // rows: moment (3), force (3)

Matrix3d Skew(const Vector3d& v) {
  Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// The linear map I -> I x of the inertia's 6 entries (xx, xy, xz, yy, yz, zz).
Eigen::Matrix<double, 3, 6> InertiaTimes(const Vector3d& x) {
  Eigen::Matrix<double, 3, 6> l;
  l << x.x(), x.y(), x.z(), 0, 0, 0,  //
      0, x.x(), 0, x.y(), x.z(), 0,   //
      0, 0, x.x(), 0, x.y(), x.z();
  return l;
}

// Body k's orientation in its parent's frame at angle q: R0 Rot(axis, q)
// (Rodrigues, on the sine and cosine every other kernel uses).
Matrix3d Pose(const RigidBody& b, double q) {
  double s, c;
  FastSinCos(q, &s, &c);
  const Vector3d& a = b.axis;
  const Matrix3d rot = c * Matrix3d::Identity() + (1 - c) * (a * a.transpose()) + s * Skew(a);
  return b.r0 * rot;
}

}  // namespace

void Regressor(const RigidChain& chain, double friction_velocity, const double* q, const double* dq, const double* ddq,
               Eigen::Ref<Eigen::MatrixXd> y) {
  const int n = chain.n;
  if (y.rows() != n || y.cols() != ParamCount(n)) throw std::logic_error("ident::Regressor: y must be N x 13 N");
  y.setZero();
  std::array<Matrix3d, kMaxJoints> r;
  std::array<Block, kMaxJoints> a;
  // Forward: each body's spatial velocity (w; u) and acceleration (al; ac),
  // gravity as the base's upward acceleration.
  Vector3d w = Vector3d::Zero(), u = Vector3d::Zero(), al = Vector3d::Zero(), ac(0, 0, chain.g);
  for (int k = 0; k < n; ++k) {
    const RigidBody& b = chain.body[static_cast<size_t>(k)];
    r[k] = Pose(b, q[k]);
    const Matrix3d rt = r[k].transpose();
    const Vector3d& p = b.p0;
    const Vector3d wk = rt * w + b.axis * dq[k];
    const Vector3d uk = rt * (u + w.cross(p));
    const Vector3d alk = rt * al + b.axis * ddq[k] + wk.cross(b.axis * dq[k]);
    const Vector3d ack = rt * (ac - p.cross(al)) + uk.cross(b.axis * dq[k]);
    w = wk, u = uk, al = alk, ac = ack;
    // f = I a + v x* I v, linear in (m, h, I):
    //   moment = I al + w x (I w) + (-[ac]x - [w]x[u]x + [u]x[w]x) h
    //   force  = m (ac + w x u) + ([al]x + [w]x[w]x) h
    Block& blk = a[k];
    blk.setZero();
    const Matrix3d sw = Skew(w), su = Skew(u);
    blk.block<3, 1>(3, 0) = ac + w.cross(u);
    blk.block<3, 3>(0, 1) = -Skew(ac) - sw * su + su * sw;
    blk.block<3, 3>(3, 1) = Skew(al) + sw * sw;
    blk.block<3, 6>(0, 4) = InertiaTimes(al) + sw * InertiaTimes(w);
  }
  // Backward: body i's force reaches every joint j <= i through the frames
  // between; joint j's row takes its axis component.
  for (int i = n - 1; i >= 0; --i) {
    Block f = a[i];
    for (int j = i;; --j) {
      const RigidBody& bj = chain.body[static_cast<size_t>(j)];
      y.block(j, BodyParam(i, 0), 1, kBodyParams) = bj.axis.transpose() * f.topRows<3>();
      if (j == 0) break;
      // To the parent's frame: n' = R n + p x (R f), f' = R f.
      const Eigen::Matrix<double, 3, kBodyParams> rn = r[j] * f.topRows<3>(), rf = r[j] * f.bottomRows<3>();
      f.topRows<3>() = rn + Skew(bj.p0) * rf;
      f.bottomRows<3>() = rf;
    }
  }
  for (int k = 0; k < n; ++k) {
    y(k, ArmatureParam(n, k)) = ddq[k];
    y(k, DampingParam(n, k)) = dq[k];
    y(k, FrictionParam(n, k)) = FastTanh(dq[k] / friction_velocity);
  }
}

Eigen::VectorXd ParametersOf(const RigidChain& chain, const JointDrives& drives) {
  const int n = chain.n;
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(ParamCount(n));
  for (int k = 0; k < n; ++k) {
    const RigidBody& b = chain.body[static_cast<size_t>(k)];
    const Matrix3d& i = b.i_o;
    pi.segment<kBodyParams>(BodyParam(k, 0)) << b.m, b.h.x(), b.h.y(), b.h.z(), i(0, 0), i(0, 1), i(0, 2), i(1, 1),
        i(1, 2), i(2, 2);
    pi[ArmatureParam(n, k)] = b.armature;
    pi[DampingParam(n, k)] = drives.damping_at(k);
    pi[FrictionParam(n, k)] = drives.friction_at(k);
  }
  return pi;
}

RigidChain WithParameters(const RigidChain& chain, const Eigen::VectorXd& pi, JointDrives* drives) {
  const int n = chain.n;
  if (pi.size() != ParamCount(n)) throw std::logic_error("ident::WithParameters: pi must hold 13 N entries");
  RigidChain out = chain;
  drives->armature = JVec::Zero(n);
  drives->damping = JVec::Zero(n);
  drives->friction = JVec::Zero(n);
  for (int k = 0; k < n; ++k) {
    RigidBody& b = out.body[static_cast<size_t>(k)];
    const auto p = pi.segment<kBodyParams>(BodyParam(k, 0));
    b.m = p[0];
    b.h = p.segment<3>(1);
    b.i_o << p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9];
    b.armature = pi[ArmatureParam(n, k)];
    drives->armature[k] = b.armature;
    drives->damping[k] = pi[DampingParam(n, k)];
    drives->friction[k] = pi[FrictionParam(n, k)];
  }
  out.Prepare();
  return out;
}

std::vector<std::string> ParameterNames(const std::vector<std::string>& link_names,
                                        const std::vector<std::string>& joint_names) {
  const size_t n = joint_names.size();
  if (link_names.size() != n) throw std::logic_error("ident::ParameterNames: one link per joint");
  std::vector<std::string> names;
  for (size_t k = 0; k < n; ++k)
    for (const char* p : kBodyParamNames) names.push_back(fmt::format("{}.{}", link_names[k], p));
  for (const char* d : {"J", "b", "fc"})
    for (size_t k = 0; k < n; ++k) names.push_back(fmt::format("{}.{}", joint_names[k], d));
  return names;
}

}  // namespace armtune::ident
