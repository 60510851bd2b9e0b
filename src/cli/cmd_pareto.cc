#include <unistd.h>

#include <iostream>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "common/error.h"
#include "sim/problem_run.h"
#include "io/atomic_file.h"
#include "io/gains_json.h"
#include "pareto/pareto.h"
#include "report/gnuplot.h"
#include "sim/trajectory_recorder.h"
#include "tune/gain_codec.h"
#include "tune/versions.h"

namespace armtune::cli {
namespace {

struct ParetoCmdOptions {
  ProblemArgs problem;
  std::string controller = "pid-smc";
  std::string objectives, algorithm, out;
  int pop = 0, gens = 0, threads = 0;
  long long seed = -1;
  bool no_check = false;
};

std::string Row(const FrontPoint& p, const GainCodec& codec, bool on_front) {
  std::string s;
  for (double v : codec.GainValues(p.x.data())) s += fmt::format("{:.10g},", v);
  for (double v : p.f) s += fmt::format("{:.10g},", v);
  for (MetricKey k : AllMetricKeys()) {
    const double v = MetricValue(p.metrics, k);
    s += p.feasible && std::isfinite(v) ? fmt::format("{:.10g},", v) : std::string(",");
  }
  return s + fmt::format("{},{},{}\n", p.rank, p.feasible ? 1 : 0, on_front ? 1 : 0);
}

std::string FrontScript(const ParetoResult& r, const std::string& title, const std::vector<std::string>& names) {
  const size_t m = r.objectives.size(), ng = names.size();
  std::string s = "# Written by armtune; rerun with: gnuplot front.gp\n"
                  "set terminal pngcairo size 1200,900 noenhanced font 'Sans,10'\nset output 'front.png.tmp'\n"
                  "set datafile separator ','\nset grid\nset key top right\n";
  const size_t panels = m == 2 ? 1 : m * (m - 1) / 2;
  if (panels > 1) s += fmt::format("set multiplot layout {},{} title \"{}\"\n", panels > 3 ? 2 : 1, panels > 3 ? 3 : panels, title);
  else s += fmt::format("set title \"{}\"\n", title);
  for (size_t a = 0; a < m; ++a)
    for (size_t b = a + 1; b < m; ++b) {
      const size_t ca = ng + 1 + a, cb = ng + 1 + b;  // columns of the objectives in front.csv
      const std::string xa(ToString(r.objectives[a])), yb(ToString(r.objectives[b]));
      // Zoomed to the hypervolume reference box (the region of interest);
      // front.csv holds the points beyond it.
      s += fmt::format("set xlabel '{}'\nset ylabel '{}'\nset xrange [0:{:.6g}]\nset yrange [0:{:.6g}]\n", xa, yb,
                       1.05 * r.ref_point[a], 1.05 * r.ref_point[b]);
      s += fmt::format("plot 'front.csv' using (column({4})==1 ? ${0} : 1/0):{1} every ::1 with points pt 7 ps 0.5 lc rgb '#bbbbbb' title 'final population', \\\n"
                       "     'front.csv' using (column({5})==1 ? ${0} : 1/0):{1} every ::1 with linespoints pt 7 ps 0.8 lc rgb '#1f5fbf' title 'Pareto front ({2})', \\\n",
                       ca, cb, r.settings.value("algorithm", "?"), 0, ng + m + AllMetricKeys().size() + 2,
                       ng + m + AllMetricKeys().size() + 3);
      if (!r.eps_front.empty())
        s += fmt::format("     'eps.csv' using {}:{} every ::1 with points pt 2 ps 1.5 lw 2 lc rgb '#cc3333' title 'epsilon-constraint', \\\n", ca, cb);
      s += fmt::format("     '-' using 1:2 with points pt 3 ps 3 lw 2 lc rgb 'black' title 'paper gains', \\\n"
                       "     '-' using 1:2 with points pt 6 ps 3 lw 2 lc rgb '#22aa22' title 'knee'\n"
                       "{:.10g},{:.10g}\ne\n", r.paper[a], r.paper[b]);
      if (r.knee >= 0) s += fmt::format("{:.10g},{:.10g}\n", r.front[static_cast<size_t>(r.knee)].f[a], r.front[static_cast<size_t>(r.knee)].f[b]);
      s += "e\n";
    }
  if (panels > 1) s += "unset multiplot\n";
  return s + "set output\n";
}

void Run(const ParetoCmdOptions& c) {
  ProblemSpec spec = LoadProblem(c.problem);
  ControllerKind kind;
  ParseControllerKind(c.controller, &kind);
  ParetoSpec& ps = spec.pareto;
  if (!c.objectives.empty()) {
    ps.objectives.clear();
    std::stringstream ss(c.objectives);
    for (std::string item; std::getline(ss, item, ',');) {
      MetricKey k;
      if (!ParseMetricKey(item, &k)) throw InputError(fmt::format("--objectives: unknown metric '{}'", item));
      ps.objectives.push_back(k);
    }
    if (ps.objectives.size() < 2 || ps.objectives.size() > 4) throw InputError("--objectives: give 2 to 4 metrics");
  }
  ParetoOptions o;
  o.algorithm = c.algorithm.empty() ? ps.algorithm : c.algorithm;
  o.pop = c.pop > 0 ? c.pop : ps.pop;
  o.gens = c.gens > 0 ? c.gens : ps.gens;
  o.seed = c.seed >= 0 ? static_cast<std::uint64_t>(c.seed) : ps.seed;
  o.threads = ResolveThreads(c.threads, ps.threads);
  o.cross_check = ps.cross_check && !c.no_check;
  const auto t0 = std::chrono::steady_clock::now();
  // Every generation on a terminal (one live line), every 10% otherwise.
  const bool tty = isatty(STDERR_FILENO) == 1;
  o.on_generation = [&](int g, double hv, size_t n) {
    const std::string line = fmt::format("pareto gen {}/{}: hypervolume {:.6g}, front {} points, {:.1f} s", g, o.gens, hv, n,
                                         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (tty)
      std::cerr << "\r" << line << "\033[K" << (g == o.gens ? "\n" : "") << std::flush;
    else if (g == 1 || g % std::max(1, o.gens / 10) == 0 || g == o.gens)
      std::cerr << "armtune: " << line << "\n";
  };
  const ParetoResult r = RunPareto(spec, kind, o);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::string suffix = std::string(ToString(kind));
  if (ps.objectives != std::vector<MetricKey>{MetricKey::kIse, MetricKey::kPeakTorque})
    for (MetricKey k : ps.objectives) suffix += "-" + std::string(ToString(k));
  const std::filesystem::path dir = c.out.empty() ? DefaultOutDir(spec, "pareto-" + suffix) : std::filesystem::path(c.out);
  const GainCodec codec(spec.RequireGains(kind), spec.tuning);
  std::string header;
  for (const auto& n : codec.names()) header += n + ",";
  std::vector<std::string> names;
  for (MetricKey k : ps.objectives) header += "objective_" + std::string(ToString(k)) + ",";
  for (MetricKey k : AllMetricKeys()) header += std::string(ToString(k)) + ",";
  header += "rank,feasible,on_front\n";
  std::string csv = header, eps = header;
  for (const auto& p : r.population) {
    const bool on = std::any_of(r.front.begin(), r.front.end(), [&](const FrontPoint& q) { return q.x == p.x; });
    csv += Row(p, codec, on);
  }
  for (const auto& p : r.eps_front) eps += Row(p, codec, true);
  nlohmann::json j = ParetoJson(spec, kind, r);
  j["libraries"] = LibraryVersions();
  j["threads_do_not_change_results"] = true;
  WriteFileAtomic(dir / "front.csv", csv);
  if (!r.eps_front.empty()) WriteFileAtomic(dir / "eps.csv", eps);
  std::string hv = "generation,hypervolume,front_size\n";
  for (size_t g = 0; g < r.hv_history.size(); ++g) hv += fmt::format("{},{:.10g},{}\n", g + 1, r.hv_history[g], r.front_size_history[g]);
  WriteFileAtomic(dir / "hypervolume.csv", hv);
  std::vector<std::string> warnings;
  std::string w;
  const std::string title = fmt::format("{}: {} Pareto front (inside the hypervolume reference box)", spec.name, ToString(kind));
  WriteFileAtomic(dir / "front.gp", FrontScript(r, title, codec.names()));
  if (!RunGnuplot(dir, "front.gp", "front.png", &w)) warnings.push_back(w);
  if (!r.hv_history.empty()) {
    WriteFileAtomic(dir / "hypervolume.gp",
                    "# Written by armtune; rerun with: gnuplot hypervolume.gp\n"
                    "set terminal pngcairo size 900,500 noenhanced font 'Sans,10'\nset output 'hypervolume.png.tmp'\n"
                    "set datafile separator ','\nset grid\nset xlabel 'generation'\nset ylabel 'hypervolume'\n"
                    "set title '" + title + ": hypervolume per generation'\n"
                    "plot 'hypervolume.csv' using 1:2 every ::1 with lines lw 2 notitle\nset output\n");
    if (!RunGnuplot(dir, "hypervolume.gp", "hypervolume.png", &w)) warnings.push_back(w);
  }
  if (r.knee >= 0) {
    TrajectoryRecorder ref, knee;
    SimulateProblem(spec, spec.RequireGains(kind), &ref);
    SimulateProblem(spec, r.front[static_cast<size_t>(r.knee)].gains, &knee);
    WriteFileAtomic(dir / "trajectory-paper.csv", ref.ToCsv());
    WriteFileAtomic(dir / "trajectory-knee.csv", knee.ToCsv());
    WriteFileAtomic(dir / "response.gp", ResponseFigureScript({{"trajectory-paper.csv", "paper gains"}, {"trajectory-knee.csv", "knee point"}},
                                                              "response.png", title + ": response of the knee point"));
    if (!RunGnuplot(dir, "response.gp", "response.png", &w)) warnings.push_back(w);
  }
  // pareto.md
  std::vector<std::string> on;
  for (MetricKey k : ps.objectives) on.emplace_back(ToString(k));
  std::string md = fmt::format("# Pareto front: {} — {}\n\nObjectives {} (all minimized), algorithm `{}`, pop {}, gens {}, seed {}, "
                               "{} evaluations in {:.1f} s.\n\n",
                               spec.name, ToString(kind), fmt::join(on, " vs "), o.algorithm, o.pop, o.gens, o.seed, r.evaluations, secs);
  md += fmt::format("Hypervolume {:.6g} against the reference point ({:.6g}) = {:g} x the paper gains' objectives.\n",
                    r.hypervolume, fmt::join(r.ref_point, ", "), ps.ref_factor);
  if (!r.eps_front.empty())
    md += fmt::format("Epsilon-constraint cross-check ({} points): hypervolume {:.6g}; union of both fronts {:.6g}; "
                      "front/union = {:.4f}, epsilon/union = {:.4f}.\n",
                      r.eps_front.size(), r.eps_hypervolume, r.union_hypervolume,
                      r.union_hypervolume > 0 ? r.hypervolume / r.union_hypervolume : 0.0,
                      r.union_hypervolume > 0 ? r.eps_hypervolume / r.union_hypervolume : 0.0);
  auto desc = [&](const FrontPoint& p) {
    std::string s;
    for (size_t i = 0; i < on.size(); ++i) s += fmt::format("{}{} = {:.4f}", i ? ", " : "", on[i], p.f[i]);
    return s + "; gains " + GainsToJson(p.gains).dump();
  };
  md += "\n## Decision support\n\n";
  md += fmt::format("- Paper gains: {}.\n", [&] {
    std::string s;
    for (size_t i = 0; i < on.size(); ++i) s += fmt::format("{}{} = {:.4f}", i ? ", " : "", on[i], r.paper[i]);
    return s;
  }());
  if (r.dominates_paper >= 0) {
    const FrontPoint& d = r.front[static_cast<size_t>(r.dominates_paper)];
    std::string imp;
    for (size_t i = 0; i < on.size(); ++i)
      imp += fmt::format("{}{} {:.1f}% lower", i ? ", " : "", on[i], 100 * (r.paper[i] - d.f[i]) / r.paper[i]);
    md += fmt::format("- **The paper's gains are dominated** (by front point {}, the most balanced of those that dominate them): {}. "
                      "That point: {}.\n", r.dominates_paper, imp, desc(d));
  } else {
    md += "- The paper's gains are not dominated by any front point.\n";
  }
  if (r.knee >= 0) md += fmt::format("- Knee point (front point {}): {}.\n", r.knee, desc(r.front[static_cast<size_t>(r.knee)]));
  if (!ps.best_under.empty())
    md += r.best_under >= 0 ? fmt::format("- Lowest {} under the [pareto] best_under limits: {}.\n", on[0], desc(r.front[static_cast<size_t>(r.best_under)]))
                            : "- No front point meets the [pareto] best_under limits.\n";
  md += "\n## Figures\n\n![front](front.png)\n\n![hypervolume](hypervolume.png)\n\n![knee response](response.png)\n";
  WriteFileAtomic(dir / "pareto.md", md);
  WriteFileAtomic(dir / "timing.json", nlohmann::json{{"wall_seconds", secs}, {"threads", o.threads}}.dump(2) + "\n");
  WriteFileAtomic(dir / "front.json", j.dump(2) + "\n");
  for (const auto& x : warnings) std::cerr << "armtune: warning: " << x << "\n";
  std::cout << md;
  std::cerr << fmt::format("armtune: wrote {}/ in {:.1f} s\n", dir.string(), secs);
}

}  // namespace

void SetupPareto(CLI::App& app) {
  auto o = std::make_shared<ParetoCmdOptions>();
  CLI::App* cmd = app.add_subcommand("pareto", "Multi-objective Pareto front of 2 to 4 metrics");
  AddProblemOptions(cmd, &o->problem);
  cmd->add_option("--controller", o->controller, "pid-smc | pid (default pid-smc)")->check(CLI::IsMember({"pid", "pid-smc"}));
  cmd->add_option("--objectives", o->objectives, "2 to 4 comma-separated metrics (default ise,peak_torque)");
  cmd->add_option("--algorithm", o->algorithm, "nsga2 | moead | nspso | eps-constraint (default nsga2)")
      ->check(CLI::IsMember({"nsga2", "moead", "nspso", "eps-constraint"}));
  cmd->add_option("--pop", o->pop, "Population size (default 64)")->check(CLI::Range(8, 100000));
  cmd->add_option("--gens", o->gens, "Generations (default 100)")->check(CLI::Range(1, 1000000));
  cmd->add_option("--seed", o->seed, "Seed (default 1)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", o->threads, "Threads (default: all cores)")->check(CLI::PositiveNumber);
  cmd->add_flag("--no-check", o->no_check, "Skip the epsilon-constraint cross-check");
  cmd->add_option("--out", o->out, "Output folder (default results/<problem>/pareto-<controller>[-objectives])");
  cmd->callback([o] { Run(*o); });
}

}  // namespace armtune::cli
