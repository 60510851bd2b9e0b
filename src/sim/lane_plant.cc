#include "sim/lane_plant.h"

#include <variant>

#include "control/controller.h"
#include "common/control_laws.h"

namespace armtune {

bool PaperLawLanes::Fits(const Controller& c, const TwoLinkArm& arm, const TwoLinkArm& first) {
  return c.paper_step() && c.nominal().two_link() != nullptr && !arm.has_friction() &&
         arm.lagrange() == first.lagrange();
}

PaperLawLanes PaperLawLanes::Of(const Controller& c, const TwoLinkArm* const* arms, int n) {
  PaperLawLanes p;
  for (int k = 0; k < kLanes; ++k) {
    const TwoLinkConstants<double>& a = arms[k < n ? k : 0]->constants();
    p.b11_const[k] = a.b11_const;
    p.b22[k] = a.b22;
    p.b22_diag[k] = a.b22_diag;
    p.m2l1l2[k] = a.m2l1l2;
    p.g1[k] = a.g1;
    p.g2[k] = a.g2;
  }
  p.lagrange = arms[0]->lagrange();
  p.nominal = c.nominal().two_link()->constants();
  const ControllerGains g = c.gains();
  const PidGains& pid = std::holds_alternative<PidGains>(g) ? std::get<PidGains>(g) : std::get<PidSmcGains>(g).pid;
  p.smc = std::holds_alternative<PidSmcGains>(g);
  for (int i = 0; i < 2; ++i) {
    p.target[i] = c.target()[i];
    p.kp[i] = pid.kp[i];
    p.kd[i] = pid.kd[i];
    p.ki[i] = pid.ki[i];
    if (p.smc) {
      p.k_sal[i] = std::get<PidSmcGains>(g).k_sal[i];
      p.sigma[i] = std::get<PidSmcGains>(g).sigma[i];
    }
  }
  p.saturate = c.limits().active();
  if (p.saturate)
    for (int i = 0; i < 2; ++i) p.limit[i] = c.limits().max_abs[i];
  return p;
}

// The scalar path is BuiltinPlant<true, false>::Rhs: Controller::PaperTorque
// (e = qf - q, f = Command(e, dq, x), tau = sat(B^(cos q2) f)), then
// TwoLinkArm::ForwardDynamicsOf<false>.
ARMTUNE_CLONES void PaperLawRhsLanes(const PaperLawLanes& p, const double (*y)[kLanes], double (*dy)[kLanes]) {
  using O = LaneOps<Lane4>;
  const Lane4 x0 = LoadLanes(y[0]), x1 = LoadLanes(y[1]), q1 = LoadLanes(y[2]), q2 = LoadLanes(y[3]);
  const Lane4 dq0 = LoadLanes(y[4]), dq1 = LoadLanes(y[5]);
  Lane4 s1, c1, s2, c2, s12;
  two_link::Trig(q1, q2, &s1, &c1, &s2, &c2, &s12);
  const Lane4 e0 = p.target[0] - q1, e1 = p.target[1] - q2;
  Lane4 f0 = laws::PidSurface(p.kp[0], p.kd[0], p.ki[0], e0, dq0, x0);
  Lane4 f1 = laws::PidSurface(p.kp[1], p.kd[1], p.ki[1], e1, dq1, x1);
  if (p.smc) {
    f0 = laws::SmcCommand(f0, O::Splat(p.k_sal[0]), O::Splat(p.sigma[0]));
    f1 = laws::SmcCommand(f1, O::Splat(p.k_sal[1]), O::Splat(p.sigma[1]));
  }
  Lane4 n00, n01, n11;
  two_link::Mass(p.nominal, c2, &n00, &n01, &n11);
  Lane4 tau0 = n00 * f0 + n01 * f1, tau1 = n01 * f0 + n11 * f1;
  if (p.saturate) {  // Eigen's cwiseMax then cwiseMin: std::max and std::min
    tau0 = O::Min(O::Max(tau0, O::Splat(-p.limit[0])), O::Splat(p.limit[0]));
    tau1 = O::Min(O::Max(tau1, O::Splat(-p.limit[1])), O::Splat(p.limit[1]));
  }
  const TwoLinkConstants<Lane4> k{LoadLanes(p.b11_const), LoadLanes(p.b22), LoadLanes(p.b22_diag),
                                  LoadLanes(p.m2l1l2),    LoadLanes(p.g1),  LoadLanes(p.g2)};
  Lane4 r0, r1, ddq0, ddq1;
  two_link::RigidResidual(k, p.lagrange, s1, s2, s12, dq0, dq1, tau0, tau1, &r0, &r1);
  two_link::Solve(k, c2, r0, r1, &ddq0, &ddq1);
  StoreLanes(e0, dy[0]);
  StoreLanes(e1, dy[1]);
  StoreLanes(dq0, dy[2]);
  StoreLanes(dq1, dy[3]);
  StoreLanes(ddq0, dy[4]);
  StoreLanes(ddq1, dy[5]);
}

}  // namespace armtune
