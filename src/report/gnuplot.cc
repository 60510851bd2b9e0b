#include "report/gnuplot.h"

#include <cstdlib>

#include <fmt/format.h>

namespace armtune {
namespace {
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
std::string GpString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

std::string ResponseFigureScript(const std::vector<PlotSeries>& series, const std::string& png,
                                 const std::string& title) {
  std::string s;
  s += "# Written by armtune; rerun with: gnuplot " + png.substr(0, png.rfind('.')) + ".gp\n";
  s += "set terminal pngcairo size 1400,900 noenhanced font 'Sans,10'\n";
  s += "set output " + GpString(png + ".tmp") + "\n";
  s += "set datafile separator ','\nset key top right\nset grid\n";
  s += "set multiplot layout 2,2 title " + GpString(title) + "\n";
  const struct { int col; const char* name; const char* ylabel; } panels[] = {
      {10, "(a) error of theta1", "e1 [rad]"},
      {11, "(b) error of theta2", "e2 [rad]"},
      {8, "(c) torque of joint 1", "tau1 [N m]"},
      {9, "(d) torque of joint 2", "tau2 [N m]"},
  };
  for (const auto& p : panels) {
    s += fmt::format("set title {}\nset xlabel 't [s]'\nset ylabel {}\nplot ", GpString(p.name),
                     GpString(p.ylabel));
    for (size_t i = 0; i < series.size(); ++i)
      s += fmt::format("{}{} using 1:{} every ::1 with lines lw 1.5 title {}", i ? ", " : "",
                       GpString(series[i].csv), p.col, GpString(series[i].title));
    s += "\n";
  }
  s += "unset multiplot\nset output\n";
  return s;
}

bool RunGnuplot(const std::filesystem::path& dir, const std::string& script, const std::string& png,
                std::string* warning) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    *warning = fmt::format("gnuplot not found: wrote {} but no {} (install gnuplot-nox)",
                           (dir / script).string(), png);
    return false;
  }
  const std::string cmd =
      fmt::format("cd {} && gnuplot {} >/dev/null 2>&1", Quote(dir.string()), Quote(script));
  std::error_code ec;
  if (std::system(cmd.c_str()) != 0 || !std::filesystem::exists(dir / (png + ".tmp"))) {
    *warning = fmt::format("gnuplot failed on {}", (dir / script).string());
    std::filesystem::remove(dir / (png + ".tmp"), ec);
    return false;
  }
  std::filesystem::rename(dir / (png + ".tmp"), dir / png, ec);
  if (ec) {
    *warning = fmt::format("cannot rename {}", (dir / (png + ".tmp")).string());
    return false;
  }
  return true;
}

}  // namespace armtune
