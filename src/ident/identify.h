// Identification of a chain arm from a log (SPEC section 14): the log
// filtered and differentiated, the base parameters estimated by weighted
// least squares with their standard errors, the fit validated on a second
// log (or the log's held-out end), and the problem's own model (the CAD
// values) scored on the same data beside it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/name_value.h"
#include "ident/base_parameters.h"
#include "ident/consistent.h"
#include "ident/robot_log.h"

namespace armtune {
class ChainArm;
}

namespace armtune::ident {

// [identify]
struct IdentifySpec {
  double cutoff_hz = 10;              // the low-pass cutoff of q [Hz], < half the log's rate (docs/identification.md: measured)
  int filter_order = 4;               // Butterworth order (run forward and backward), 1..8
  double validation_fraction = 0.25;  // without --validate: the log's end held out, 0 <= f < 1
  double max_relative_std = 0.1;      // base parameters above this relative standard error are named poorly excited
  double prior_weight = 1.0;          // the consistent fit's prior: each parameter's std = its problem value / sqrt(w)
  double min_speed = 0.1;             // [rad/s] a joint's torque rows below this speed are left out (Coulomb friction's switch)
  int threads = 0;                    // 0 = all cores

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("cutoff_hz", &cutoff_hz));
    a->Visit(Field("filter_order", &filter_order));
    a->Visit(Field("validation_fraction", &validation_fraction));
    a->Visit(Field("max_relative_std", &max_relative_std));
    a->Visit(Field("prior_weight", &prior_weight));
    a->Visit(Field("min_speed", &min_speed));
    a->Visit(Field("threads", &threads));
  }
  bool operator==(const IdentifySpec&) const = default;
  std::string Validate() const;  // "" or a sentence that begins with the offending key
};

// A log filtered (zero-phase Butterworth of q, tau and any logged dq),
// differentiated and trimmed of the filter's edges. InputError, naming the
// log, for a log that is not uniformly sampled (intervals within 1 % of
// their mean), whose rate puts the cutoff at or above its Nyquist frequency,
// or that is too short for the filter.
struct ProcessedLog {
  SampleSet samples;
  double rate_hz = 0;  // 1 / the mean sampling interval
  double t0 = 0;       // the time of the first kept sample [s]
  long trimmed = 0;    // samples dropped at each end
};
ProcessedLog Preprocess(const RobotLog& log, const IdentifySpec& spec);

// The closed-loop replay (SPEC section 14): the run a log states (its
// controller, gains and commanded positions, robot_log.h) simulated on the
// identified arm and on the problem's own model, each from the logged first
// q at rest, and compared with the logged q at every sample.
struct Replay {
  std::string source;      // which log: "validation" (LOG2) or "log"
  std::string controller;  // as the log states it
  long samples = 0;        // the log's samples (a run that stopped early is compared up to its stop)
  double duration_s = 0;
  Eigen::VectorXd rms_identified, rms_problem;  // RMS of q_sim - q_log per joint [rad]
  Eigen::VectorXd max_identified, max_problem;  // the largest |q_sim - q_log| per joint [rad]
  std::string stop_identified, stop_problem;    // empty, or why the simulated run stopped early
};

struct Identification {
  IdentifySpec spec;               // as run
  std::string log_source;          // LOG
  std::string log_sha256, validation_sha256;  // of the logs (ident/robot_bag.h; set by the caller that read them)
  std::string log_topic;                      // the bags' topic; empty for CSV logs
  std::vector<std::string> names;  // the standard parameters (ParameterNames)
  BaseParameters base;
  Eigen::VectorXd prior;           // the problem's own base parameters (P pi of its model)
  BaseFit fit;
  Eigen::VectorXd relative_std;    // std / max(|beta|, |prior|) per base parameter
  std::vector<int> poorly_excited; // base indices above max_relative_std (or not identifiable at all)
  double rate_hz = 0;
  long train_samples = 0, validation_samples = 0, trimmed = 0;
  std::string validation_source;   // the log it ran on: LOG2, or the end of LOG
  Eigen::VectorXd train_rms, prior_train_rms;            // torque residual RMS per joint [N m]
  Eigen::VectorXd validation_rms, prior_validation_rms;  // empty without validation data
  // The figure's data: the validation samples (the training ones without),
  // every k-th so that at most 4000 remain: t, the measured torque and the
  // torques the fit and the problem's model predict (rows x joints).
  Eigen::VectorXd plot_t;
  Eigen::MatrixXd plot_measured, plot_identified, plot_prior;
  std::string plot_source;
  // The physically consistent standard parameters (a build with Ceres), the
  // problem's own, and the torque RMS of the consistent model per joint.
  Eigen::VectorXd prior_pi;
  std::optional<ConsistentFit> consistent;
  Eigen::VectorXd consistent_train_rms, consistent_validation_rms;
  // The validation log's stated run (LOG2, else LOG), replayed; set by the
  // caller that holds the problem (runs/replay.h), in a build with Ceres.
  std::optional<Replay> replay;
};

// `log` (and `validate`, when given) on the arm of the problem; the arm's
// own parameters are the prior and the comparison.
Identification Identify(const ChainArm& arm, const RobotLog& log, const RobotLog* validate, const IdentifySpec& spec);

}  // namespace armtune::ident
