#include "ident/robot_bag.h"

#include <cmath>
#include <map>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "common/error.h"
#include "common/input_file.h"
#include "io/sha256.h"

namespace armtune::ident {

namespace fs = std::filesystem;

namespace {

std::string JointList(const std::vector<std::string>& joints) {
  std::vector<std::string> quoted;
  for (const auto& j : joints) quoted.push_back("'" + j + "'");
  return fmt::format("{}", fmt::join(quoted, ", "));
}

[[noreturn]] void McapError(const std::string& where) {
  throw InputError(fmt::format(
      "{}: an MCAP bag, which this armtune cannot read (Debian has no maintained MCAP library): convert it to "
      "sqlite3 storage with `ros2 bag convert -i BAG -o out.yaml`, out.yaml naming storage_id: sqlite3",
      where));
}

}  // namespace

RobotLog LogFromJointStates(std::span<const JointStateMessage> messages, const std::vector<std::string>& joints,
                            const std::string& source, const std::string& topic) {
  const std::string where = fmt::format("{} (topic {})", source, topic);
  if (messages.empty()) throw InputError(fmt::format("{}: no sensor_msgs/JointState messages on the topic", where));
  const int n = static_cast<int>(joints.size());
  const long rows = static_cast<long>(messages.size());
  std::map<std::string, int> joint_index;
  for (int j = 0; j < n; ++j) joint_index[joints[static_cast<size_t>(j)]] = j;
  RobotLog log;
  log.source = source;
  log.joints = joints;
  log.t.resize(rows);
  log.q.resize(rows, n);
  log.tau.resize(rows, n);
  const bool rates = !messages.front().velocity.empty();
  if (rates) log.dq.resize(rows, n);
  const std::int64_t first = messages.front().stamp_ns();
  std::vector<int> column;
  std::vector<char> seen;
  for (long k = 0; k < rows; ++k) {
    const JointStateMessage& m = messages[static_cast<size_t>(k)];
    const std::string at = fmt::format("{}: message {}", where, k + 1);
    const size_t names = m.name.size();
    if (m.position.size() != names)
      throw InputError(fmt::format("{}: {} positions for {} joint names", at, m.position.size(), names));
    if (m.effort.size() != names)
      throw InputError(fmt::format("{}: {} efforts for {} joint names (identification needs every joint's effort)", at,
                                   m.effort.size(), names));
    if (rates ? m.velocity.size() != names : !m.velocity.empty())
      throw InputError(fmt::format("{}: {} velocities for {} joint names (give every message's velocity or none; the "
                                   "first message has {})",
                                   at, m.velocity.size(), names, messages.front().velocity.size()));
    column.assign(names, -1);
    seen.assign(static_cast<size_t>(n), 0);
    for (size_t i = 0; i < names; ++i) {
      const auto it = joint_index.find(m.name[i]);
      if (it == joint_index.end())
        throw InputError(fmt::format("{}: joint '{}' is not a joint of the problem's arm (its joints: {})", at,
                                     m.name[i].substr(0, 200), JointList(joints)));
      if (seen[static_cast<size_t>(it->second)])
        throw InputError(fmt::format("{}: joint '{}' appears twice", at, m.name[i]));
      seen[static_cast<size_t>(it->second)] = 1;
      column[i] = it->second;
    }
    for (int j = 0; j < n; ++j)
      if (!seen[static_cast<size_t>(j)])
        throw InputError(fmt::format("{}: no joint '{}' (the problem's arm has it)", at, joints[static_cast<size_t>(j)]));
    if (m.nanosec >= 1000000000u)
      throw InputError(fmt::format("{}: header.stamp.nanosec = {} is not below 1e9", at, m.nanosec));
    const std::int64_t ns = m.stamp_ns();
    if (k > 0 && ns <= messages[static_cast<size_t>(k - 1)].stamp_ns())
      throw InputError(fmt::format("{}: its header stamp {}.{:09d} s is not after the previous message's {}.{:09d} s", at,
                                   m.sec, m.nanosec, messages[static_cast<size_t>(k - 1)].sec,
                                   messages[static_cast<size_t>(k - 1)].nanosec));
    // Exact for any log shorter than 104 days (2^53 ns); division rounds once.
    log.t[k] = static_cast<double>(ns - first) / 1e9;
    for (size_t i = 0; i < names; ++i) {
      const int j = column[i];
      for (auto [value, what] : {std::pair{m.position[i], "position"}, std::pair{m.effort[i], "effort"},
                                 std::pair{rates ? m.velocity[i] : 0.0, "velocity"}})
        if (!std::isfinite(value))
          throw InputError(fmt::format("{}: joint '{}': its {} is not a finite number", at, m.name[i], what));
      log.q(k, j) = m.position[i];
      log.tau(k, j) = m.effort[i];
      if (rates) log.dq(k, j) = m.velocity[i];
    }
  }
  return log;
}

LogFormat LogFormatOf(const fs::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".mcap") McapError(path.string());
  if (ext == ".bag") return LogFormat::kRos1Bag;
  if (ext == ".db3" || path.filename() == "metadata.yaml") return LogFormat::kRos2Bag;
  const bool folder = ReadInputThrough([&] {
                        std::error_code ec;
                        return std::string(fs::is_directory(path, ec) ? "d" : "f");
                      }) == "d";
  return folder ? LogFormat::kRos2Bag : LogFormat::kCsv;
}

bool ReadsRos2Bags() {
#ifdef ARMTUNE_HAVE_ROS2_BAGS
  return true;
#else
  return false;
#endif
}

bool ReadsRos1Bags() {
#ifdef ARMTUNE_HAVE_ROS1_BAGS
  return true;
#else
  return false;
#endif
}

RobotLog ReadRobotLog(const fs::path& path, const std::vector<std::string>& joints, const std::string& topic,
                      std::string* sha256) {
  const LogFormat format = LogFormatOf(path);
  if (format == LogFormat::kCsv) return ReadLogCsv(path, joints, sha256);
  const std::string where = path.string();
  const std::string text = ReadInputThrough([&]() -> std::string {
    std::vector<JointStateMessage> messages;
    if (format == LogFormat::kRos2Bag) {
#ifdef ARMTUNE_HAVE_ROS2_BAGS
      messages = ReadRos2JointStates(path, topic);
#else
      throw InputError(fmt::format("{}: a ROS 2 bag, and this armtune was built without ROS 2 bags (rebuild with "
                                   "-DARMTUNE_WITH_ROS2_BAGS=ON: libsqlite3-dev, libfastcdr-dev, libyaml-cpp-dev)",
                                   where));
#endif
    } else {
#ifdef ARMTUNE_HAVE_ROS1_BAGS
      messages = ReadRos1JointStates(path, topic);
#else
      throw InputError(fmt::format("{}: a ROS 1 bag, and this armtune was built without ROS 1 bags (rebuild with "
                                   "-DARMTUNE_WITH_ROS1_BAGS=ON: librosbag-dev, libsensor-msgs-dev)",
                                   where));
#endif
    }
    return FormatLogCsv(LogFromJointStates(messages, joints, where, topic));
  });
  if (sha256) *sha256 = Sha256Hex(text);
  return ParseLogCsv(text, where, joints);
}

}  // namespace armtune::ident
