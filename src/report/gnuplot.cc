#include "report/gnuplot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

#include "cost/metric_key.h"
#include "sim/trajectory_recorder.h"

namespace armtune {

GnuplotScript::GnuplotScript(const std::string& png, int width, int height) : png_(png) {
  text_ = "# Written by armtune; rerun with: gnuplot " + png.substr(0, png.rfind('.')) + ".gp\n";
  text_ += fmt::format("set terminal pngcairo size {},{} noenhanced font 'Sans,10'\n", width, height);
  text_ += "set output " + Str(png + ".tmp") + "\n";
  text_ += "set datafile separator ','\n";
}

std::string GnuplotScript::Str(std::string_view s) {
  // A single-quoted gnuplot string is the one form gnuplot never looks into:
  // no backslash escapes, no `command` substitution, no @macro expansion
  // (all three happen inside double quotes or on the bare line). Its only
  // special character is the quote itself, written twice. A line break would
  // end the command, so control characters become spaces.
  std::string out = "'";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\'') out += "''";
    else if (u < 0x20 || u == 0x7f) out += ' ';
    else out += c;
  }
  return out + "'";
}

GnuplotScript ResponseFigure(const std::vector<PlotSeries>& series, const std::string& png, const std::string& title,
                             bool tracking, int joints) {
  // Columns of TrajectoryRecorder::Header(joints).
  struct Panel {
    std::string name;
    std::string ylabel;
    int col;
    int ref_col;  // > 0: also draw the reference from this column of the first series
  };
  const int n = joints;
  auto col = [n](int group, int i) { return TrajectoryRecorder::Column(n, group, i); };
  std::vector<Panel> step_panels, tracking_panels;
  int per_row = 2;
  if (n == 2) {  // the layout of the paper's Figs. 2-5
    step_panels = {
        {"(a) error of theta1", "e1 [rad]", col(4, 0), 0},
        {"(b) error of theta2", "e2 [rad]", col(4, 1), 0},
        {"(c) torque of joint 1", "tau1 [N m]", col(3, 0), 0},
        {"(d) torque of joint 2", "tau2 [N m]", col(3, 1), 0},
    };
    tracking_panels = {
        {"(a) theta1 and its reference", "q1 [rad]", col(1, 0), col(5, 0)},
        {"(b) theta2 and its reference", "q2 [rad]", col(1, 1), col(5, 1)},
        {"(c) tracking error e1 = qd1 - q1", "e1 [rad]", col(4, 0), 0},
        {"(d) tracking error e2 = qd2 - q2", "e2 [rad]", col(4, 1), 0},
        {"(e) torque of joint 1", "tau1 [N m]", col(3, 0), 0},
        {"(f) torque of joint 2", "tau2 [N m]", col(3, 1), 0},
    };
  } else {  // one row per joint: (q and q_d,) error, torque
    for (int i = 0; i < n; ++i) {
      const int j = i + 1;
      step_panels.push_back({fmt::format("error of joint {}", j), fmt::format("e{} [rad]", j), col(4, i), 0});
      step_panels.push_back({fmt::format("torque of joint {}", j), fmt::format("tau{} [N m]", j), col(3, i), 0});
      tracking_panels.push_back({fmt::format("joint {} and its reference", j), fmt::format("q{} [rad]", j), col(1, i), col(5, i)});
      tracking_panels.push_back({fmt::format("tracking error of joint {}", j), fmt::format("e{} [rad]", j), col(4, i), 0});
      tracking_panels.push_back({fmt::format("torque of joint {}", j), fmt::format("tau{} [N m]", j), col(3, i), 0});
    }
    per_row = tracking ? 3 : 2;
  }
  const std::vector<Panel>& panels = tracking ? tracking_panels : step_panels;
  const int rows = static_cast<int>(panels.size()) / per_row;
  GnuplotScript s(png, per_row == 3 ? 1800 : 1400, n == 2 ? (tracking ? 1250 : 900) : 120 + 300 * rows);
  s << "set key top right\nset grid\n";
  s << fmt::format("set multiplot layout {},{} title {}\n", rows, per_row, GnuplotScript::Str(title));
  for (const Panel& p : panels) {
    s << fmt::format("set title {}\nset xlabel 't [s]'\nset ylabel {}\nplot ", GnuplotScript::Str(p.name),
                     GnuplotScript::Str(p.ylabel));
    if (p.ref_col > 0 && !series.empty())
      s << fmt::format("{} using 1:{} every ::1 with lines lw 2 dt 2 lc rgb 'black' title 'reference q_d', ",
                       GnuplotScript::Str(series[0].csv), p.ref_col);
    for (size_t i = 0; i < series.size(); ++i)
      // Tracking: explicit line types, so that a series keeps its colour in the
      // panels that also draw the reference.
      s << fmt::format("{}{} using 1:{} every ::1 with lines {}lw 1.5 title {}", i ? ", " : "",
                       GnuplotScript::Str(series[i].csv), p.col, tracking ? fmt::format("lt {} ", i + 1) : "",
                       GnuplotScript::Str(series[i].title));
    s << "\n";
  }
  s << "unset multiplot\n";
  return s;
}

GnuplotScript BoxPlotFigure(const std::string& png, const std::string& csv, const std::vector<std::string>& groups,
                            const std::string& title, bool has_final) {
  GnuplotScript s(png, 1400, 900);
  s << "set style fill solid 0.35 border -1\nset style boxplot outliers pointtype 7\n"
       "set style data boxplot\nset boxwidth 0.5\nset grid ytics\nunset key\nset xtics rotate by -20\n";
  s << "set xtics (";
  for (size_t k = 0; k < groups.size(); ++k) s << fmt::format("{}{} {}", k ? ", " : "", GnuplotScript::Str(groups[k]), k + 1);
  s << fmt::format(")\nset xrange [0.3:{}.7]\n", groups.size());
  s << "set multiplot layout 2,2 title " + GnuplotScript::Str(title) + "\n";
  const char* names[] = {"ise [rad^2 s]", has_final ? "settling_time [s]" : "rms_error [rad]", "peak_torque [N m]",
                         "chattering_tv [N m]"};
  for (int c = 0; c < 4; ++c) {
    s << fmt::format("set title {}\nplot ", GnuplotScript::Str(names[c]));
    for (size_t k = 0; k < groups.size(); ++k)
      s << fmt::format("{}{} using ({}):(column(1)=={} ? column({}) : 1/0) every ::1", k ? ", " : "",
                       GnuplotScript::Str(csv), k + 1, k, c + 2);
    s << "\n";
  }
  s << "unset multiplot\n";
  return s;
}

namespace {
// The box plot's four panels; a sine has no settling time, so rms error stands in.
std::array<MetricKey, 4> BoxPlotKeys(bool has_final) {
  return {MetricKey::kIse, has_final ? MetricKey::kSettlingTime : MetricKey::kRmsError, MetricKey::kPeakTorque,
          MetricKey::kChatteringTv};
}
}  // namespace

std::string BoxPlotHeader(bool has_final) {
  std::string h = "gain_set";
  for (MetricKey k : BoxPlotKeys(has_final)) {
    h += ',';
    h += ToString(k);
  }
  h += '\n';
  return h;
}

std::string BoxPlotRow(size_t group, const Metrics& m) {
  std::string row = fmt::format("{}", group);
  for (MetricKey k : BoxPlotKeys(m.has_final_value)) {
    const double v = MetricValue(m, k);  // +inf: not settled
    row += std::isfinite(v) ? fmt::format(",{:.10g}", v) : std::string(",NaN");
  }
  return row + "\n";
}

bool StartGnuplot(const std::filesystem::path& dir, const std::string& script, const std::string& png,
                  GnuplotRun* run, std::string* warning) {
  // gnuplot runs with no shell in between (posix_spawnp, in `dir`, reading
  // the script by name), so no file or folder name is ever parsed as a command.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  std::string arg0 = "gnuplot", arg1 = script;
  char* argv[] = {arg0.data(), arg1.data(), nullptr};
  pid_t pid = -1;
  const int err = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  run->script = script;
  run->png = png;
  run->pid = -1;
  if (err == ENOENT) {
    *warning = fmt::format("gnuplot not found: wrote {} but no {} (install gnuplot-nox)", script, png);
    return false;
  }
  if (err != 0) {
    *warning = fmt::format("gnuplot failed on {}", script);
    return false;
  }
  run->pid = pid;
  return true;
}

bool FinishGnuplot(const std::filesystem::path& dir, const GnuplotRun& run, std::string* warning) {
  int status = 0;
  while (waitpid(run.pid, &status, 0) < 0 && errno == EINTR) {
  }
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  std::error_code ec;
  if (!ok || !std::filesystem::exists(dir / (run.png + ".tmp"))) {
    *warning = fmt::format("gnuplot failed on {}", run.script);
    std::filesystem::remove(dir / (run.png + ".tmp"), ec);
    return false;
  }
  std::filesystem::rename(dir / (run.png + ".tmp"), dir / run.png, ec);
  if (ec) {
    *warning = fmt::format("cannot rename {}.tmp", run.png);
    return false;
  }
  return true;
}

}  // namespace armtune
