#include <iostream>
#include <thread>

#include <fmt/format.h>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "common/error.h"
#include "compare/compare.h"
#include "io/atomic_file.h"
#include "io/gains_json.h"
#include "io/sha256.h"
#include "report/gnuplot.h"

namespace armtune::cli {
namespace {

struct CompareOptions {
  ProblemArgs problem;
  std::vector<std::string> tuned;
  std::string scenarios;
  std::string out;
  int threads = 0;
  bool json = false;
};

// A tuning report's tuned gains, checked to belong to this problem.
GainSet FromReport(const ProblemSpec& spec, const std::string& path) {
  const nlohmann::json r = ReadJsonFile(path, "--tuned");
  ControllerKind kind;
  if (!r.is_object() || r.value("command", "") != "tune" || !r.contains("gains") || !r["gains"].contains("tuned") ||
      !r.contains("controller") || !r["controller"].is_string() || !ParseControllerKind(r["controller"].get<std::string>(), &kind) ||
      !r.contains("problem") || !r["problem"].contains("sha256"))
    throw InputError(fmt::format("--tuned {}: not a tuning report written by armtune tune", path));
  const std::string sha = Sha256Hex(spec.text);
  if (r["problem"]["sha256"] != sha)
    throw InputError(fmt::format("--tuned {}: tuned for another problem ({}, sha256 {}...), not {} (sha256 {}...)", path,
                                 r["problem"].value("source", "?"), r["problem"]["sha256"].get<std::string>().substr(0, 12),
                                 spec.source, sha.substr(0, 12)));
  return {fmt::format("{} (tuned)", ToString(kind)), path, kind,
          GainsFromJson(r["gains"]["tuned"], kind, "--tuned " + path + " (gains.tuned)")};
}

std::string MonteCarloScript(const CompareResult& r, const std::string& title) {
  std::string s = "# Written by armtune; rerun with: gnuplot montecarlo.gp\n"
                  "set terminal pngcairo size 1400,900 noenhanced font 'Sans,10'\nset output 'montecarlo.png.tmp'\n"
                  "set datafile separator ','\nset style fill solid 0.35 border -1\nset style boxplot outliers pointtype 7\n"
                  "set style data boxplot\nset boxwidth 0.5\nset grid ytics\nunset key\nset xtics rotate by -20\n";
  s += "set xtics (";
  for (size_t k = 0; k < r.rows.size(); ++k) s += fmt::format("{}\"{}\" {}", k ? ", " : "", r.rows[k].label, k + 1);
  s += fmt::format(")\nset xrange [0.3:{}.7]\n", r.rows.size());
  s += "set multiplot layout 2,2 title \"" + title + "\"\n";
  const char* names[] = {"ise [rad^2 s]", "settling_time [s]", "peak_torque [N m]", "chattering_tv [N m]"};
  for (int c = 0; c < 4; ++c) {
    s += fmt::format("set title '{}'\nplot ", names[c]);
    for (size_t k = 0; k < r.rows.size(); ++k)
      s += fmt::format("{}'montecarlo.csv' using ({}):(column(1)=={} ? column({}) : 1/0) every ::1", k ? ", " : "", k + 1, k, c + 2);
    s += "\n";
  }
  return s + "unset multiplot\nset output\n";
}

void Run(const CompareOptions& o) {
  const ProblemSpec spec = LoadProblem(o.problem);
  std::vector<GainSet> rows = PaperGainSets(spec);
  std::vector<std::string> reports = o.tuned;
  if (reports.empty()) {
    for (const char* c : {"pid", "pid-smc"}) {
      const auto p = DefaultOutDir(spec, std::string("tune-") + c) / "report.json";
      if (std::filesystem::exists(p)) reports.push_back(p.string());
    }
  }
  for (const std::string& p : reports) rows.push_back(FromReport(spec, p));
  std::vector<std::string> scenarios = spec.compare.scenarios;
  if (!o.scenarios.empty()) {
    scenarios.clear();
    std::stringstream ss(o.scenarios);
    for (std::string item; std::getline(ss, item, ',');) scenarios.push_back(item);
  }
  const int threads = ResolveThreads(o.threads, spec.compare.threads);
  const auto t0 = std::chrono::steady_clock::now();
  std::cerr << fmt::format("armtune: compare {}: {} gain sets x {} scenarios on {} threads\n", spec.stem, rows.size(),
                           scenarios.size(), threads);
  const CompareResult res = RunCompare(spec, rows, scenarios, threads, true);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const std::filesystem::path dir = o.out.empty() ? DefaultOutDir(spec, "compare") : std::filesystem::path(o.out);
  const nlohmann::json j = CompareJson(spec, res);
  std::vector<PlotSeries> series;
  for (size_t k = 0; k < rows.size(); ++k) {
    if (res.nominal_trajectories[k].rows().empty()) continue;
    const std::string csv = fmt::format("trajectory-{}.csv", k + 1);
    WriteFileAtomic(dir / csv, res.nominal_trajectories[k].ToCsv());
    series.push_back({csv, rows[k].label});
  }
  std::vector<std::string> warnings;
  std::string w;
  if (!series.empty()) {
    WriteFileAtomic(dir / "response.gp", ResponseFigureScript(series, "response.png", spec.name + ": nominal responses"));
    if (!RunGnuplot(dir, "response.gp", "response.png", &w)) warnings.push_back(w);
  }
  for (const ScenarioResult& s : res.scenarios) {
    if (!s.monte_carlo) continue;
    std::string mc = "gain_set,ise,settling_time,peak_torque,chattering_tv\n";
    for (size_t k = 0; k < s.samples.size(); ++k)
      for (const RunOutcome& x : s.samples[k]) {
        if (!x.ok) continue;
        const auto st = x.metrics.settling_time;
        mc += fmt::format("{},{:.10g},{},{:.10g},{:.10g}\n", k, x.metrics.ise, st ? fmt::format("{:.10g}", *st) : "NaN",
                          x.metrics.peak_torque, x.metrics.chattering_tv);
      }
    WriteFileAtomic(dir / "montecarlo.csv", mc);
    WriteFileAtomic(dir / "montecarlo.gp", MonteCarloScript(res, spec.name + ": " + s.description));
    if (!RunGnuplot(dir, "montecarlo.gp", "montecarlo.png", &w)) warnings.push_back(w);
  }
  WriteFileAtomic(dir / "compare.csv", CompareCsv(res));
  WriteFileAtomic(dir / "compare.md", CompareMarkdown(spec, res));
  WriteFileAtomic(dir / "compare.json", j.dump(2) + "\n");
  for (const auto& x : warnings) std::cerr << "armtune: warning: " << x << "\n";
  if (o.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << CompareMarkdown(spec, res);
  }
  std::cerr << fmt::format("armtune: wrote {}/ in {:.1f} s\n", dir.string(), secs);
}

}  // namespace

void SetupCompare(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand("compare", "Paper and tuned gains side by side under nominal and off-nominal conditions");
  AddProblemOptions(cmd, &o->problem);
  cmd->add_option("--tuned", o->tuned,
                  "Tuning report(s) whose tuned gains join the comparison (default: results/<problem>/tune-*/report.json)");
  cmd->add_option("--scenarios", o->scenarios,
                  "Comma-separated subset of nominal,sampled,paper-printed,torque-limit,mismatch,noise");
  cmd->add_option("--threads", o->threads, "Threads (default: all cores)")->check(CLI::PositiveNumber);
  cmd->add_option("--out", o->out, "Output folder (default results/<problem>/compare)");
  cmd->add_flag("--json", o->json, "Print compare.json's object on stdout");
  cmd->callback([o] { Run(*o); });
}

}  // namespace armtune::cli
