// Each subcommand: an options struct, a Setup that binds its flags, a Run.
// The table of them (Commands) is the one place that lists them by name.
#pragma once

#include <span>
#include <string>

#include <CLI/CLI.hpp>

namespace armtune::cli {

void SetupSimulate(CLI::App& app);
void SetupTune(CLI::App& app);
void SetupVerify(CLI::App& app);
void SetupCompare(CLI::App& app);
void SetupPareto(CLI::App& app);
void SetupExport(CLI::App& app);
void SetupIdentify(CLI::App& app);
void SetupExcite(CLI::App& app);
void SetupServe(CLI::App& app);

// Every subcommand: its name, the function that binds its flags, and its
// role under mpirun. A distributed command runs on every rank (its batches
// spread over them); a root-only one runs on rank 0 alone, as a single
// process that enters no collective, and the other ranks end at once.
// A command this build left out has no setup and says what it needs.
struct Command {
  const char* name;
  void (*setup)(CLI::App&);
  bool distributed;
  const char* missing = nullptr;  // why this build has no such command
};
std::span<const Command> Commands();
// The entry named `name`, or nullptr.
const Command* FindCommand(const std::string& name);

// Thrown after a command has said why it failed (a report that does not
// verify, an interrupted run whose best-so-far report was written): exit 1.
struct ExitFailure {};

}  // namespace armtune::cli
