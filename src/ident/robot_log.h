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
  long samples() const { return t.size(); }
  bool has_rates() const { return dq.size() > 0; }
};

// The largest log read: 1 GiB (an hour of a seven-joint arm at 1 kHz with
// every column is about 0.6 GB as text).
inline constexpr std::uintmax_t kMaxLogBytes = std::uintmax_t{1} << 30;

// *sha256, when given, receives the sha256 of the file's bytes (reports name the log by it).
RobotLog ReadLogCsv(const std::filesystem::path& path, const std::vector<std::string>& joints, std::string* sha256 = nullptr);
// The same from the file's text; `source` names it in messages.
RobotLog ParseLogCsv(std::string_view text, const std::string& source, const std::vector<std::string>& joints);

// Writes a log as CSV (by index: t, q1.., dq1.. when present, tau1..),
// every number with 17 significant digits, so ParseLogCsv reads it back
// bit for bit.
std::string FormatLogCsv(const RobotLog& log);

}  // namespace armtune::ident
