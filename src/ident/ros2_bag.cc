// ROS 2 bags (rosbag2, sqlite3 storage): metadata.yaml read with yaml-cpp,
// the .db3 files with SQLite, each message's CDR payload with eProsima Fast
// CDR. The schema read is rosbag2's: topics(id, name, type,
// serialization_format, ...) and messages(id, topic_id, timestamp, data),
// the columns every rosbag2 version since Foxy has.
#include <fstream>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include "common/error.h"
#include "ident/robot_bag.h"

namespace armtune::ident {

namespace fs = std::filesystem;

namespace {

// The largest message decoded: a JointState of a thousand joints is about
// 40 kB; anything near a mebibyte is not one.
constexpr size_t kMaxMessageBytes = size_t{1} << 20;
constexpr const char* kJointStateType = "sensor_msgs/msg/JointState";

struct Database {
  sqlite3* db = nullptr;
  ~Database() { sqlite3_close(db); }
};
struct Statement {
  sqlite3_stmt* s = nullptr;
  ~Statement() { sqlite3_finalize(s); }
};

std::string Text(sqlite3_stmt* s, int col) {
  const unsigned char* t = sqlite3_column_text(s, col);
  return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
}

[[noreturn]] void McapStorage(const std::string& where) {
  throw InputError(fmt::format(
      "{}: an MCAP bag, which this armtune cannot read (Debian has no maintained MCAP library): convert it to "
      "sqlite3 storage with `ros2 bag convert -i BAG -o out.yaml`, out.yaml naming storage_id: sqlite3",
      where));
}

// The bag's storage files, in the order metadata.yaml lists them.
std::vector<fs::path> StorageFiles(const fs::path& path) {
  std::error_code ec;
  if (path.extension() == ".db3") return {path};
  const fs::path folder = path.filename() == "metadata.yaml" ? path.parent_path() : path;
  const fs::path meta = folder / "metadata.yaml";
  const std::string where = meta.string();
  if (!fs::is_regular_file(meta, ec))
    throw InputError(fmt::format("{}: no such file (a rosbag2 folder holds one; `ros2 bag reindex` writes it again)", where));
  YAML::Node info;
  try {
    std::ifstream in(meta);
    // metadata.yaml is a few kilobytes; a large one is not rosbag2's.
    if (fs::file_size(meta, ec) > (size_t{1} << 24)) throw InputError(where + ": larger than 16 MiB, not a rosbag2 metadata file");
    info = YAML::Load(in)["rosbag2_bagfile_information"];
    if (!info || !info.IsMap()) throw InputError(where + ": not a rosbag2 metadata file (no rosbag2_bagfile_information)");
    const std::string storage = info["storage_identifier"] ? info["storage_identifier"].as<std::string>() : "";
    if (storage == "mcap") McapStorage(folder.string());
    if (storage != "sqlite3")
      throw InputError(fmt::format("{}: storage_identifier '{}'; armtune reads sqlite3 bags (ros2 bag convert writes one)",
                                   where, storage.substr(0, 100)));
    const std::string compression = info["compression_format"] ? info["compression_format"].as<std::string>() : "";
    if (!compression.empty())
      throw InputError(fmt::format("{}: a bag compressed with {}; write an uncompressed copy with `ros2 bag convert`",
                                   where, compression.substr(0, 100)));
    std::vector<fs::path> files;
    const YAML::Node list = info["relative_file_paths"];
    if (!list || !list.IsSequence() || list.size() == 0)
      throw InputError(where + ": relative_file_paths names no storage file");
    for (const auto& f : list) {
      const fs::path rel = f.as<std::string>();
      if (rel.extension() == ".mcap") McapStorage(folder.string());
      // rosbag2 names the files relative to the folder; older versions gave
      // the folder's name too.
      fs::path file = folder / rel;
      if (!fs::exists(file, ec)) file = folder / rel.filename();
      files.push_back(file);
    }
    return files;
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: not a rosbag2 metadata file ({})", where, e.what()));
  }
}

void ReadStorageFile(const fs::path& file, const std::string& topic, std::vector<JointStateMessage>* out) {
  const std::string where = file.string();
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(fmt::format("{}: no such file (a storage file of the bag)", where));
  Database db;
  if (sqlite3_open_v2(where.c_str(), &db.db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
    throw InputError(fmt::format("{}: cannot open it as an SQLite database ({})", where, sqlite3_errmsg(db.db)));
  auto damaged = [&](const std::string& doing) {
    return InputError(fmt::format("{}: {}: {} (a truncated or damaged .db3)", where, doing, sqlite3_errmsg(db.db)));
  };
  {
    // A truncated file can still answer the first queries; SQLite's own
    // structural check reads every page once.
    Statement check;
    if (sqlite3_prepare_v2(db.db, "PRAGMA quick_check", -1, &check.s, nullptr) != SQLITE_OK)
      throw damaged("checking the database");
    const int rc = sqlite3_step(check.s);
    if (rc != SQLITE_ROW) throw damaged("checking the database");
    if (const std::string verdict = Text(check.s, 0); verdict != "ok")
      throw InputError(fmt::format("{}: a damaged database (SQLite's check: {})", where, verdict.substr(0, 200)));
  }
  Statement topics;
  if (sqlite3_prepare_v2(db.db, "SELECT id, name, type, serialization_format FROM topics", -1, &topics.s, nullptr) !=
      SQLITE_OK)
    throw InputError(fmt::format("{}: not a rosbag2 sqlite3 file (no topics table: {})", where, sqlite3_errmsg(db.db)));
  std::vector<std::string> names;
  sqlite3_int64 id = -1;
  for (;;) {
    const int rc = sqlite3_step(topics.s);
    if (rc == SQLITE_DONE) break;
    if (rc != SQLITE_ROW) throw damaged("reading its topics");
    const std::string name = Text(topics.s, 1);
    names.push_back(name);
    if (name != topic) continue;
    const std::string type = Text(topics.s, 2), format = Text(topics.s, 3);
    if (type != kJointStateType)
      throw InputError(fmt::format("{}: topic {} carries {}, not {}", where, topic, type.substr(0, 200), kJointStateType));
    if (format != "cdr")
      throw InputError(fmt::format("{}: topic {} is serialized as '{}', not cdr", where, topic, format.substr(0, 100)));
    id = sqlite3_column_int64(topics.s, 0);
  }
  if (id < 0) {
    for (auto& n : names) n = n.substr(0, 200);
    throw InputError(fmt::format("{}: no topic {} (the bag has {})", where, topic,
                                 names.empty() ? std::string("no topics") : fmt::format("{}", fmt::join(names, ", "))));
  }
  Statement messages;
  if (sqlite3_prepare_v2(db.db, "SELECT data FROM messages WHERE topic_id = ? ORDER BY timestamp, id", -1, &messages.s,
                         nullptr) != SQLITE_OK ||
      sqlite3_bind_int64(messages.s, 1, id) != SQLITE_OK)
    throw InputError(fmt::format("{}: not a rosbag2 sqlite3 file (no messages table: {})", where, sqlite3_errmsg(db.db)));
  for (;;) {
    const int rc = sqlite3_step(messages.s);
    if (rc == SQLITE_DONE) break;
    if (rc != SQLITE_ROW) throw damaged("reading its messages");
    const auto* data = static_cast<const unsigned char*>(sqlite3_column_blob(messages.s, 0));
    const size_t bytes = static_cast<size_t>(sqlite3_column_bytes(messages.s, 0));
    const std::string what = fmt::format("{}: topic {}, message {}", where, topic, out->size() + 1);
    if (bytes > kMaxMessageBytes)
      throw InputError(fmt::format("{}: {} bytes, not a JointState (at most {})", what, bytes, kMaxMessageBytes));
    out->push_back(DecodeJointStateCdr({data, data ? bytes : 0}, what));
  }
}

}  // namespace

JointStateMessage DecodeJointStateCdr(std::span<const unsigned char> payload, const std::string& what) {
  if (payload.size() < 4) throw InputError(fmt::format("{}: {} bytes, not a CDR payload", what, payload.size()));
  if (payload.size() > kMaxMessageBytes)
    throw InputError(fmt::format("{}: {} bytes, not a JointState (at most {})", what, payload.size(), kMaxMessageBytes));
  // Fast CDR's buffer takes a mutable pointer; deserializing only reads it.
  eprosima::fastcdr::FastBuffer buffer(const_cast<char*>(reinterpret_cast<const char*>(payload.data())), payload.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  JointStateMessage m;
  try {
    cdr.read_encapsulation();
    std::int32_t sec = 0;
    cdr >> sec >> m.nanosec >> m.frame_id >> m.name >> m.position >> m.velocity >> m.effort;
    m.sec = sec;
  } catch (const eprosima::fastcdr::exception::Exception& e) {
    throw InputError(fmt::format("{}: not a sensor_msgs/msg/JointState CDR payload ({})", what, e.what()));
  }
  // A ROS 2 string is a C string: a NUL inside one (which Fast CDR would
  // keep on reading and drop on writing) is not a name any robot sends.
  if (m.frame_id.find('\0') != std::string::npos)
    throw InputError(fmt::format("{}: header.frame_id holds a NUL character", what));
  for (size_t i = 0; i < m.name.size(); ++i)
    if (m.name[i].find('\0') != std::string::npos)
      throw InputError(fmt::format("{}: joint name {} holds a NUL character", what, i + 1));
  return m;
}

std::vector<unsigned char> EncodeJointStateCdr(const JointStateMessage& m) {
  // Fast CDR skips the alignment padding without writing it: a zeroed
  // buffer of at least the encoded size keeps the padding bytes zero (and
  // defined), as CDR writers put them.
  size_t bound = 4 + 8 + 8 + m.frame_id.size() + 4 + 3 * 16;
  for (const auto& n : m.name) bound += 8 + n.size();
  bound += 8 * (m.position.size() + m.velocity.size() + m.effort.size());
  std::vector<char> bytes(bound, 0);
  eprosima::fastcdr::FastBuffer buffer(bytes.data(), bytes.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS, eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  cdr << static_cast<std::int32_t>(m.sec) << m.nanosec << m.frame_id << m.name << m.position << m.velocity << m.effort;
  const auto* begin = reinterpret_cast<const unsigned char*>(bytes.data());
  return {begin, begin + cdr.getSerializedDataLength()};
}

std::vector<JointStateMessage> ReadRos2JointStates(const fs::path& path, const std::string& topic) {
  std::vector<JointStateMessage> messages;
  for (const fs::path& file : StorageFiles(path)) ReadStorageFile(file, topic, &messages);
  return messages;
}

}  // namespace armtune::ident
