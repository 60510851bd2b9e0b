#include "ident/robot_log.h"

#include <charconv>
#include <cmath>
#include <map>
#include <optional>

#include <fmt/format.h>

#include "common/error.h"
#include "common/input_file.h"
#include "io/sha256.h"

namespace armtune::ident {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> Fields(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    out.push_back(Trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

// What a header column holds: time, or joint j's q, dq, tau or commanded q.
struct Column {
  enum Kind { kTime, kQ, kDq, kTau, kQref } kind;
  int joint = -1;
};

std::optional<Column> ColumnOf(std::string_view name, const std::vector<std::string>& joints) {
  if (name == "t") return Column{Column::kTime};
  const int n = static_cast<int>(joints.size());
  for (auto [prefix, kind] : {std::pair{"tau", Column::kTau}, std::pair{"dq", Column::kDq},
                              std::pair{"qref", Column::kQref}, std::pair{"q", Column::kQ}}) {
    const std::string_view p(prefix);
    if (!name.starts_with(p)) continue;
    std::string_view rest = name.substr(p.size());
    if (rest.starts_with("_")) {  // by name
      rest.remove_prefix(1);
      for (int j = 0; j < n; ++j)
        if (rest == joints[static_cast<size_t>(j)]) return Column{kind, j};
      return std::nullopt;
    }
    int index = 0;  // by index, 1..N
    const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), index);
    if (ec == std::errc() && end == rest.data() + rest.size() && !rest.starts_with("0") && index >= 1 && index <= n)
      return Column{kind, index - 1};
    return std::nullopt;
  }
  return std::nullopt;
}

const char* KindName(Column::Kind k) {
  return k == Column::kQ ? "q" : k == Column::kDq ? "dq" : k == Column::kQref ? "qref" : "tau";
}

// The header line's columns: t, and q and tau per joint (dq for all joints
// or none), each named once. InputError naming the line otherwise.
std::vector<Column> HeaderColumns(const std::vector<std::string_view>& fields, const std::string& source, long line_no,
                                  const std::vector<std::string>& joints) {
  const int n = static_cast<int>(joints.size());
  std::vector<Column> columns;
  std::map<std::pair<int, int>, std::string> seen;
  for (std::string_view f : fields) {
    const std::optional<Column> c = ColumnOf(f, joints);
    if (!c)
      throw InputError(
          fmt::format("{}: line {}: unknown column '{}' (expected t, and per joint q, tau and optionally dq "
                      "and qref, by index 1..{} as q1 or by name as q_{})",
                      source, line_no, f, n, joints.empty() ? "joint" : joints.front()));
    const auto key = std::pair{static_cast<int>(c->kind), c->joint};
    if (seen.count(key))
      throw InputError(fmt::format("{}: line {}: columns '{}' and '{}' name the same quantity", source, line_no, seen[key], f));
    seen[key] = std::string(f);
    columns.push_back(*c);
  }
  if (!seen.count({Column::kTime, -1})) throw InputError(fmt::format("{}: line {}: the header has no column 't'", source, line_no));
  int dq_count = 0, qref_count = 0;
  for (int j = 0; j < n; ++j) {
    for (Column::Kind k : {Column::kQ, Column::kTau})
      if (!seen.count({k, j}))
        throw InputError(fmt::format("{}: line {}: the header has no {} column for joint {} ('{}')", source, line_no,
                                     KindName(k), j + 1, joints[static_cast<size_t>(j)]));
    dq_count += static_cast<int>(seen.count({Column::kDq, j}));
    qref_count += static_cast<int>(seen.count({Column::kQref, j}));
  }
  for (auto [count, what] : {std::pair{dq_count, "dq"}, std::pair{qref_count, "qref"}})
    if (count != 0 && count != n)
      throw InputError(fmt::format("{}: line {}: {} columns for {} of {} joints (give all or none)", source, line_no,
                                   what, count, n));
  return columns;
}

// A `# replay key = value` comment line: the run the log states. Other
// comment lines, `# replay` ones without an `=` among them, are free text.
void ReadReplayLine(std::string_view comment, const std::string& source, long line_no, RobotLog* log) {
  constexpr std::string_view kPrefix = "replay ";
  comment = Trim(comment);
  const size_t eq = comment.find('=');
  if (!comment.starts_with(kPrefix) || eq == std::string_view::npos) return;
  const std::string_view key = Trim(comment.substr(kPrefix.size(), eq - kPrefix.size())),
                         value = Trim(comment.substr(eq + 1));
  std::string* slot = key == "controller" ? &log->replay_controller : key == "gains" ? &log->replay_gains : nullptr;
  if (!slot || value.empty())
    throw InputError(
        fmt::format("{}: line {}: '# {}': expected '# replay controller = pid' (or pid-smc) or "
                    "'# replay gains = {{...}}' (JSON)",
                    source, line_no, comment));
  if (!slot->empty()) throw InputError(fmt::format("{}: line {}: a second '# replay {}' line", source, line_no, key));
  if (key == "controller" && value != "pid" && value != "pid-smc")
    throw InputError(
        fmt::format("{}: line {}: # replay controller = {}: expected pid or pid-smc", source, line_no, value));
  *slot = std::string(value);
  if (key == "gains") log->replay_gains_line = line_no;
}

}  // namespace

RobotLog ParseLogCsv(std::string_view text, const std::string& source, const std::vector<std::string>& joints) {
  const int n = static_cast<int>(joints.size());
  RobotLog log;
  log.source = source;
  log.joints = joints;
  std::vector<Column> columns;
  std::vector<std::vector<double>> values;  // per column
  size_t pos = 0;
  long line_no = 0;
  double last_t = 0;
  while (pos < text.size()) {
    const size_t nl = text.find('\n', pos);
    const std::string_view raw = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line_no;
    const std::string_view line = Trim(raw);
    if (line.empty()) continue;
    if (line.front() == '#') {
      ReadReplayLine(line.substr(1), source, line_no, &log);
      continue;
    }
    const std::vector<std::string_view> fields = Fields(line);
    if (columns.empty()) {  // the header
      columns = HeaderColumns(fields, source, line_no, joints);
      values.resize(columns.size());
      continue;
    }
    if (fields.size() != columns.size())
      throw InputError(fmt::format("{}: line {}: {} fields, the header has {}", source, line_no, fields.size(), columns.size()));
    for (size_t c = 0; c < fields.size(); ++c) {
      double v = 0;
      const std::string_view f = fields[c];
      const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
      if (ec != std::errc() || end != f.data() + f.size() || f.empty() || !std::isfinite(v))
        throw InputError(fmt::format("{}: line {}, field {}: '{}' is not a finite number", source, line_no, c + 1, f));
      if (columns[c].kind == Column::kTime) {
        if (!values[c].empty() && !(v > last_t))
          throw InputError(fmt::format("{}: line {}: t = {} is not after the previous sample's t = {}", source, line_no, f,
                                       last_t));
        last_t = v;
      }
      values[c].push_back(v);
    }
  }
  if (columns.empty()) throw InputError(fmt::format("{}: no header line (t, q1.., tau1..)", source));
  const long rows = static_cast<long>(values.front().size());
  log.t.resize(rows);
  log.q.resize(rows, n);
  log.tau.resize(rows, n);
  bool rates = false, commanded = false;
  for (const Column& c : columns)
    rates = rates || c.kind == Column::kDq, commanded = commanded || c.kind == Column::kQref;
  if (rates) log.dq.resize(rows, n);
  if (commanded) log.qref.resize(rows, n);
  const int stated = static_cast<int>(commanded) + !log.replay_controller.empty() + !log.replay_gains.empty();
  if (stated != 0 && stated != 3)
    throw InputError(
        fmt::format("{}: the log states part of the run that made it: {}; a replay needs the commanded "
                    "positions (qref columns), '# replay controller = ...' and '# replay gains = {{...}}'",
                    source,
                    !commanded                      ? "no qref columns"
                    : log.replay_controller.empty() ? "no '# replay controller' line"
                                                    : "no '# replay gains' line"));
  for (size_t c = 0; c < columns.size(); ++c) {
    const Eigen::Map<const Eigen::VectorXd> v(values[c].data(), rows);
    switch (columns[c].kind) {
      case Column::kTime: log.t = v; break;
      case Column::kQ: log.q.col(columns[c].joint) = v; break;
      case Column::kDq: log.dq.col(columns[c].joint) = v; break;
      case Column::kTau: log.tau.col(columns[c].joint) = v; break;
      case Column::kQref:
        log.qref.col(columns[c].joint) = v;
        break;
    }
  }
  return log;
}

RobotLog ReadLogCsv(const std::filesystem::path& path, const std::vector<std::string>& joints, std::string* sha256) {
  const std::string where = path.string();
  const std::string text = ReadInputFile(path, kMaxLogBytes, InputFileMessages::For(where, kMaxLogBytes));
  if (sha256) *sha256 = Sha256Hex(text);
  return ParseLogCsv(text, where, joints);
}

std::string FormatLogCsv(const RobotLog& log) {
  const long n = log.q.cols();
  std::string out;
  if (log.states_run())
    out += fmt::format("# replay controller = {}\n# replay gains = {}\n", log.replay_controller, log.replay_gains);
  out += "t";
  for (long j = 1; j <= n; ++j) out += fmt::format(",q{}", j);
  if (log.has_rates())
    for (long j = 1; j <= n; ++j) out += fmt::format(",dq{}", j);
  for (long j = 1; j <= n; ++j) out += fmt::format(",tau{}", j);
  if (log.states_run())
    for (long j = 1; j <= n; ++j) out += fmt::format(",qref{}", j);
  out += '\n';
  for (long i = 0; i < log.samples(); ++i) {
    out += fmt::format("{:.17g}", log.t[i]);
    for (long j = 0; j < n; ++j) out += fmt::format(",{:.17g}", log.q(i, j));
    if (log.has_rates())
      for (long j = 0; j < n; ++j) out += fmt::format(",{:.17g}", log.dq(i, j));
    for (long j = 0; j < n; ++j) out += fmt::format(",{:.17g}", log.tau(i, j));
    if (log.states_run())
      for (long j = 0; j < n; ++j) out += fmt::format(",{:.17g}", log.qref(i, j));
    out += '\n';
  }
  return out;
}

}  // namespace armtune::ident
