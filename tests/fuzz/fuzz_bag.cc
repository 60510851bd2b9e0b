// libFuzzer harness: the JointState messages of a robot's bag (SPEC
// section 16) as their CDR payloads, decoded with Fast CDR and made into a
// log. The input holds up to 8 payloads, each after a 2-byte little-endian
// length. Whatever decodes must encode and decode back to the same message,
// and whatever becomes a log must read back from its CSV text bit for bit.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/error.h"
#include "ident/robot_bag.h"

namespace {
bool Same(const armtune::ident::JointStateMessage& a, const armtune::ident::JointStateMessage& b) {
  auto bits = [](const std::vector<double>& x, const std::vector<double>& y) {
    if (x.size() != y.size()) return false;
    for (size_t i = 0; i < x.size(); ++i)
      if (__builtin_memcmp(&x[i], &y[i], sizeof(double)) != 0) return false;
    return true;
  };
  return a.sec == b.sec && a.nanosec == b.nanosec && a.frame_id == b.frame_id && a.name == b.name &&
         bits(a.position, b.position) && bits(a.velocity, b.velocity) && bits(a.effort, b.effort);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace armtune::ident;
  std::vector<JointStateMessage> messages;
  size_t at = 0;
  while (at + 2 <= size && messages.size() < 8) {
    const size_t n = std::min<size_t>(data[at] | (size_t{data[at + 1]} << 8), size - at - 2);
    at += 2;
    try {
      JointStateMessage m = DecodeJointStateCdr({data + at, n}, "fuzz");
      if (!Same(DecodeJointStateCdr(EncodeJointStateCdr(m), "again"), m)) __builtin_trap();
      messages.push_back(std::move(m));
    } catch (const armtune::InputError&) {
    }
    at += n;
  }
  try {
    const RobotLog log = LogFromJointStates(messages, {"a", "b"}, "fuzz", "/joint_states");
    const RobotLog back = ParseLogCsv(FormatLogCsv(log), "again", {"a", "b"});
    if (back.t != log.t || back.q != log.q || back.tau != log.tau || back.dq != log.dq) __builtin_trap();
  } catch (const armtune::InputError&) {
  }
  return 0;
}
