// libFuzzer harness: the problem-file loader (TOML syntax, strict keys,
// types, Validate rules, then the resolved dump read back).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/error.h"
#include "problem/problem_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const armtune::ProblemSpec s = armtune::ParseProblem(text, "fuzz.toml");
    // A problem that loads must dump to text that loads to the same problem.
    const armtune::ProblemSpec b = armtune::ParseProblem(armtune::DumpResolvedProblem(s), "resolved.toml");
    if (!(static_cast<const armtune::ProblemConfig&>(s) == static_cast<const armtune::ProblemConfig&>(b))) __builtin_trap();
  } catch (const armtune::InputError&) {
  }
  return 0;
}
