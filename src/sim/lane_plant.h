// Four built-in arms under one controller with the paper's law, their
// continuous right-hand sides (y = [x q dq]) in one pass: one arm per lane
// of common/lanes.h. Lane k computes exactly the operations of the scalar
// right-hand side of that arm (sim/simulator.cc's BuiltinPlant with the
// paper's step law; the formulas are the templates of model/two_link_arm.h
// and common/control_laws.h), so its numbers are the scalar path's, bit for bit.
#pragma once

#include "common/lanes.h"
#include "model/two_link_arm.h"

namespace armtune {

class Controller;

struct PaperLawLanes {
  // The arms, one per lane (a lane without an arm repeats another's).
  double b11_const[kLanes], b22[kLanes], b22_diag[kLanes], m2l1l2[kLanes], g1[kLanes], g2[kLanes];
  bool lagrange = true;  // every lane's Coriolis model
  // The controller, shared by every lane.
  TwoLinkConstants<double> nominal{};
  double target[2]{}, kp[2]{}, kd[2]{}, ki[2]{}, k_sal[2]{}, sigma[2]{};
  bool smc = false;       // the switching term (PID-SMC), else PID
  bool saturate = false;  // torque limits
  double limit[2]{};

  // Whether the lanes can run this arm under this controller: the paper's
  // step law (Controller::paper_step) on built-in arms without friction,
  // all with the same Coriolis model as lane 0.
  static bool Fits(const Controller& c, const TwoLinkArm& arm, const TwoLinkArm& first);
  // Lanes for arms[0..n) (n in 1..kLanes) under c; Fits must hold for each.
  static PaperLawLanes Of(const Controller& c, const TwoLinkArm* const* arms, int n);
};

// dy[i][k] = the right-hand side's component i for lane k at state y[i][k].
void PaperLawRhsLanes(const PaperLawLanes& p, const double (*y)[kLanes], double (*dy)[kLanes]);

}  // namespace armtune
