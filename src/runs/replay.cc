#include "runs/replay.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <fmt/format.h>

#include "control/gains.h"
#include "io/json_file.h"
#include "io/toml_archive.h"
#include "report/gains_json.h"
#include "runs/requests.h"
#include "sim/trajectory_recorder.h"

namespace armtune {
namespace {

// The commanded positions as a csv reference's text: t from 0, q1..qN, every
// number to 17 digits (read back bit for bit).
std::string CommandedPath(const ident::RobotLog& log) {
  const long n = log.qref.cols();
  std::string csv = "t";
  for (long j = 1; j <= n; ++j) csv += fmt::format(",q{}", j);
  csv += '\n';
  for (long i = 0; i < log.samples(); ++i) {
    csv += fmt::format("{:.17g}", log.t[i] - log.t[0]);
    for (long j = 0; j < n; ++j) csv += fmt::format(",{:.17g}", log.qref(i, j));
    csv += '\n';
  }
  return csv;
}

// `config` with the log's task: from rest at the logged first q along the
// commanded path for the log's duration. Every file it names is attached.
ProblemSpec ReplayProblem(ProblemConfig config, ProblemAttachments files, const ident::RobotLog& log,
                          const std::string& source) {
  const long last = log.samples() - 1;
  TaskSpec& task = config.task;
  task = TaskSpec{};
  task.reference = ReferenceKind::kCsv;
  task.file = "replay-reference.csv";
  task.q0 = log.q.row(0).transpose();
  task.qf = log.qref.row(last).transpose();
  task.duration_s = log.t[last] - log.t[0];
  config.uncertainty = UncertaintySpec{};
  config.write_identification = false;
  files.reference_csv = CommandedPath(log);
  files.identified_draws.reset();
  files.sealed = true;
  return ParseProblem(WriteToml(config), source, files);
}

// Replays on `spec`: the RMS and the largest |q_sim - q_log| per joint, and
// why the run stopped early, if it did (then the samples it reached count).
void Compare(const ProblemSpec& spec, ControllerKind kind, const ControllerGains& gains, const ident::RobotLog& log,
             Eigen::VectorXd* rms, Eigen::VectorXd* max, std::string* stop) {
  const SimulateRun run = SimulateGains(spec, kind, gains, "replay");
  if (!run.result.status.ok())
    *stop = fmt::format("at t = {:.6g} s: {}", run.result.status.t, run.result.status.reason);
  const std::vector<TrajectoryRecorder::Row>& rows = run.trajectory.rows();
  const int n = static_cast<int>(log.q.cols());
  rms->setZero(n);
  max->setZero(n);
  long count = 0;
  size_t k = 0;
  for (long i = 0; i < log.samples() && !rows.empty(); ++i) {
    const double t = log.t[i] - log.t[0];
    if (t > rows.back()[0]) break;
    while (k + 1 < rows.size() && rows[k + 1][0] < t) ++k;
    const TrajectoryRecorder::Row& a = rows[k];
    const TrajectoryRecorder::Row& b = rows[std::min(k + 1, rows.size() - 1)];
    const double w = b[0] > a[0] ? std::clamp((t - a[0]) / (b[0] - a[0]), 0.0, 1.0) : 0.0;
    for (int j = 0; j < n; ++j) {
      const size_t c = static_cast<size_t>(TrajectoryRecorder::Column(n, 1, j) - 1);
      const double e = a[c] + w * (b[c] - a[c]) - log.q(i, j);
      (*rms)[j] += e * e;
      (*max)[j] = std::max((*max)[j], std::abs(e));
    }
    ++count;
  }
  *rms = count > 0 ? Eigen::VectorXd((*rms / static_cast<double>(count)).cwiseSqrt())
                   : Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
}

}  // namespace

ident::Replay ReplayLog(const ProblemSpec& spec, const IdentifiedModel& identified, const ident::RobotLog& log,
                        std::string which) {
  ident::Replay r;
  r.source = std::move(which);
  r.controller = log.replay_controller;
  r.samples = log.samples();
  r.duration_s = log.t[log.samples() - 1] - log.t[0];
  ControllerKind kind{};
  ParseControllerKind(log.replay_controller, &kind);  // robot_log.cc admits pid and pid-smc only
  const std::string where = fmt::format("{}: line {}: # replay gains", log.source, log.replay_gains_line);
  const ControllerGains gains = GainsFromJson(ParseJsonStrict(log.replay_gains, where), kind, where, spec.joints());
  ProblemAttachments files;
  files.robot_urdf = spec.urdf_text;
  if (spec.nominal_arm) files.nominal_urdf = spec.nominal_urdf_text;
  const ProblemSpec problem = ReplayProblem(spec, files, log, spec.source);
  files.robot_urdf = identified.urdf;
  files.nominal_urdf.reset();
  const ProblemSpec fit = ReplayProblem(identified.config, files, log, spec.source);
  Compare(fit, kind, gains, log, &r.rms_identified, &r.max_identified, &r.stop_identified);
  Compare(problem, kind, gains, log, &r.rms_problem, &r.max_problem, &r.stop_problem);
  return r;
}

}  // namespace armtune
