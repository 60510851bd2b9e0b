// Runs the armtune binary as a user would, for the CLI tests.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace armtune::testing {

struct CliResult {
  int status;       // exit status (128 + signal if killed)
  std::string out;  // stdout
  std::string err;  // stderr
};

// `armtune <args>` in `cwd` (args are passed through the shell as written).
inline CliResult RunArmtune(const std::string& args, const std::filesystem::path& cwd) {
  const std::filesystem::path err_file = cwd / "stderr.txt";
  const std::string cmd = "cd '" + cwd.string() + "' && '" ARMTUNE_BIN "' " + args + " 2>'" + err_file.string() + "'";
  CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  std::ifstream in(err_file);
  r.err.assign(std::istreambuf_iterator<char>(in), {});
  return r;
}

inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace armtune::testing
