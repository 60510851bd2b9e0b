// Each subcommand: an options struct, a Setup that binds its flags, a Run.
#pragma once

#include <CLI/CLI.hpp>

namespace armtune::cli {

void SetupSimulate(CLI::App& app);
void SetupTune(CLI::App& app);
void SetupVerify(CLI::App& app);

// Thrown by verify when a report does not reproduce: exit status 1.
struct VerifyFailed {};

}  // namespace armtune::cli
