// libFuzzer harness: a robot log for `armtune identify --log` (the CSV
// reader, then the filter and the differences on whatever it accepted).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/error.h"
#include "ident/identify.h"
#include "ident/robot_log.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const armtune::ident::RobotLog log = armtune::ident::ParseLogCsv(text, "fuzz.csv", {"a", "b"});
    // What reads must write back to the same numbers.
    const armtune::ident::RobotLog back = armtune::ident::ParseLogCsv(armtune::ident::FormatLogCsv(log), "again", {"a", "b"});
    if (back.t != log.t || back.q != log.q || back.tau != log.tau || back.dq != log.dq) __builtin_trap();
    // A cutoff a tenth of the log's Nyquist frequency: the filter then needs
    // some 160 samples, which a short input can hold.
    if (log.samples() < 2) return 0;
    const double rate = static_cast<double>(log.samples() - 1) / (log.t[log.samples() - 1] - log.t[0]);
    if (!(rate > 0) || !(rate < 1e300)) return 0;
    armtune::ident::IdentifySpec spec;
    spec.cutoff_hz = rate / 20;
    try {
      (void)armtune::ident::Preprocess(log, spec);
    } catch (const armtune::InputError&) {
    }
  } catch (const armtune::InputError&) {
  }
  return 0;
}
