// libFuzzer harness: a --gains JSON file (strict JSON reading, then the
// gains of either controller).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/error.h"
#include "io/json_file.h"
#include "report/gains_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json j = armtune::ParseJsonStrict(text, "--gains fuzz.json");
    for (armtune::ControllerKind k : {armtune::ControllerKind::kPid, armtune::ControllerKind::kPidSmc}) {
      try {
        const armtune::ControllerGains g = armtune::GainsFromJson(j, k, "--gains fuzz.json");
        // Gains that read must write back to the same gains.
        if (armtune::GainsToJson(armtune::GainsFromJson(armtune::GainsToJson(g), k, "again")) != armtune::GainsToJson(g))
          __builtin_trap();
      } catch (const armtune::InputError&) {
      }
    }
  } catch (const armtune::InputError&) {
  }
  return 0;
}
