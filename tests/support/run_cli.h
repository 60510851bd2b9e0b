// Runs the armtune binary as a user would, for the CLI tests.
#pragma once

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace armtune::testing {

struct CliResult {
  int status;       // exit status (128 + signal if killed)
  std::string out;  // stdout
  std::string err;  // stderr
};

// `armtune <args>` in `cwd` (args are passed through the shell as written).
// stderr goes through a private temporary file, so a run leaves nothing in
// `cwd` (a run in the source tree once left a file there that a commit took).
inline CliResult RunArmtune(const std::string& args, const std::filesystem::path& cwd) {
  std::string err_name = (std::filesystem::temp_directory_path() / "armtune-test-stderr-XXXXXX").string();
  const int err_fd = mkstemp(err_name.data());
  if (err_fd >= 0) close(err_fd);
  const std::string cmd = "cd '" + cwd.string() + "' && '" ARMTUNE_BIN "' " + args + " 2>'" + err_name + "'";
  CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  {
    std::ifstream in(err_name);
    r.err.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::filesystem::remove(err_name);
  return r;
}

// Starts `armtune <args>` in `cwd` without waiting for it: stdout goes to
// /dev/null, stderr to `stderr_fd` (or /dev/null). Returns the pid.
inline pid_t SpawnArmtune(const std::filesystem::path& cwd, std::vector<std::string> args, int stderr_fd = -1) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(cwd.c_str()) != 0) _exit(127);
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(stderr_fd >= 0 ? stderr_fd : null, 2);
    std::vector<char*> argv{const_cast<char*>(ARMTUNE_BIN)};
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(ARMTUNE_BIN, argv.data());
    _exit(127);
  }
  return pid;
}

inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace armtune::testing
