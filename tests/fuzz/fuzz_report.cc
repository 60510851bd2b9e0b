// libFuzzer harness: the report reader behind `armtune verify` (strict JSON,
// then the report's shape, embedded problem and gains). The re-simulation
// that follows in verify is not fuzzed: it runs only on well-formed reports.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/error.h"
#include "io/json_file.h"
#include "report/tune_report.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json j = armtune::ParseJsonStrict(text, "verify fuzz.json");
    armtune::ParseTuneReport(j, "fuzz.json");
  } catch (const armtune::InputError&) {
  }
  return 0;
}
