// Each subcommand: an options struct, a Setup that binds its flags, a Run.
#pragma once

#include <CLI/CLI.hpp>

namespace armtune::cli {

void SetupSimulate(CLI::App& app);

}  // namespace armtune::cli
