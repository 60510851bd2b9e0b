// A robot's log as identification reads it (SPEC section 14): time, joint
// positions, joint torques and, optionally, joint rates, one row per
// sample, the joints in the problem's order.
//
// The CSV form: a header naming the columns, then one row of numbers per
// sample. Columns: `t` [s], and per joint either by index (`q1`..`qN`,
// `tau1`..`tauN`, `dq1`..`dqN`) or by the joint's name (`q_<name>`,
// `tau_<name>`, `dq_<name>`), in any order. Every q and tau column is
// required; dq is all or none. Lines that are blank or start with `#` are
// skipped. Input errors name the file and the line: a column the header
// does not know or names twice, a row with another number of fields, a
// field that is not a finite number, a time not after the one before.
//
// What ran, for the closed-loop replay (SPEC section 14): the commanded
// positions as columns `qref1`..`qrefN` (or `qref_<name>`; all or none),
// and two comment lines, `# replay controller = pid` (or pid-smc) and
// `# replay gains = {...}` (a JSON object with the keys of a [gains.*]
// table). The log states a run when it has all three; some but not all of
// them is an input error naming what is missing.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace armtune::ident {

struct RobotLog {
  std::string source;               // the file, as given (messages, reports)
  std::vector<std::string> joints;  // the problem's joint names, in order
  Eigen::VectorXd t;                // [s], increasing
  Eigen::MatrixXd q, tau, dq;       // samples x joints; dq empty when the log has none
  // The run the log states (see above); all empty when it states none.
  Eigen::MatrixXd qref;           // the commanded q, samples x joints
  std::string replay_controller;  // as written: "pid" or "pid-smc"
  std::string replay_gains;       // the JSON text as written
  long replay_gains_line = 0;     // its line, for messages
  long samples() const { return t.size(); }
  bool has_rates() const { return dq.size() > 0; }
  bool states_run() const { return qref.size() > 0; }
};

// The largest log read: 1 GiB (an hour of a seven-joint arm at 1 kHz with
// every column is about 0.6 GB as text).
inline constexpr std::uintmax_t kMaxLogBytes = std::uintmax_t{1} << 30;

// *sha256, when given, receives the sha256 of the file's bytes (reports name the log by it).
RobotLog ReadLogCsv(const std::filesystem::path& path, const std::vector<std::string>& joints, std::string* sha256 = nullptr);
// The same from the file's text; `source` names it in messages.
RobotLog ParseLogCsv(std::string_view text, const std::string& source, const std::vector<std::string>& joints);

// Writes a log as CSV (by index: t, q1.., dq1.. when present, tau1..,
// qref1.. and the replay lines when it states a run), every number with 17
// significant digits, so ParseLogCsv reads it back bit for bit.
std::string FormatLogCsv(const RobotLog& log);

}  // namespace armtune::ident
