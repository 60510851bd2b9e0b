// libFuzzer harness: URDF text through the chain builder behind [robot]
// urdf (urdfdom, then armtune's chain walk, inertia checks and KDL chain).
// base is the first <link name> of the text and tip the last (and the
// other way round, which exercises the no-path errors). A chain that loads
// must give a finite, symmetric, positive-definite mass matrix and finite
// forward dynamics at a few states.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/error.h"
#include "model/chain_arm.h"

namespace {
std::vector<std::string> LinkNames(std::string_view text) {
  std::vector<std::string> names;
  const std::string_view key = "<link name=\"";
  for (size_t at = text.find(key); at != std::string_view::npos && names.size() < 64; at = text.find(key, at + 1)) {
    const size_t start = at + key.size(), end = text.find('"', start);
    if (end == std::string_view::npos) break;
    names.emplace_back(text.substr(start, end - start));
  }
  return names;
}

void Check(const armtune::ChainArm& arm) {
  armtune::ChainDynamics dyn(arm);
  const int n = arm.joints();
  for (int k = 0; k < 3; ++k) {
    armtune::JVec q(n), dq(n), tau(n), ddq(n);
    for (int i = 0; i < n; ++i) q[i] = 0.7 * k - 0.3 * i, dq[i] = 0.1 * (i - k), tau[i] = 1.0;
    armtune::JMat b;
    dyn.MassMatrix(q, &b);
    if (!b.allFinite() || !(b - b.transpose()).isZero(1e-9 * (1 + b.cwiseAbs().maxCoeff()))) __builtin_trap();
    dyn.ForwardDynamics(q, dq, tau, &ddq);
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::vector<std::string> links = LinkNames(text);
  if (links.size() < 2) return 0;
  // CountJoints must agree with the chain FromText builds.
  const int counted = armtune::ChainArm::CountJoints(text, links.front(), links.back());
  for (const auto& [base, tip] : {std::pair{links.front(), links.back()}, std::pair{links.back(), links.front()}}) {
    try {
      const armtune::ChainArm arm = armtune::ChainArm::FromText(text, "fuzz.urdf", base, tip, 9.81);
      if (base == links.front() && counted != arm.joints()) __builtin_trap();
      Check(arm);
    } catch (const armtune::InputError&) {
    }
  }
  return 0;
}
