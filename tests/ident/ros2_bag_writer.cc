#include <sqlite3.h>

#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "ident/robot_bag.h"
#include "ident/bag_writer.h"

namespace armtune::testing {

namespace {
void Exec(sqlite3* db, const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string what = err ? err : "?";
    sqlite3_free(err);
    throw std::runtime_error("test bag: " + what);
  }
}
}  // namespace

void WriteRos2Bag(const std::filesystem::path& folder, const std::vector<BagTopic>& topics) {
  std::filesystem::create_directories(folder);
  const std::string db_name = folder.filename().string() + "_0.db3";
  const std::filesystem::path db_path = folder / db_name;
  std::filesystem::remove(db_path);
  sqlite3* db = nullptr;
  if (sqlite3_open(db_path.c_str(), &db) != SQLITE_OK) throw std::runtime_error("test bag: cannot create " + db_path.string());
  // rosbag2's sqlite3 schema (Humble and later keep these columns).
  Exec(db, "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
           "INSERT INTO schema VALUES (3, 'humble');"
           "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
           "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
           "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, "
           "data BLOB NOT NULL);"
           "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
           "BEGIN;");
  sqlite3_stmt* topic_row = nullptr;
  sqlite3_stmt* message_row = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", -1, &topic_row, nullptr);
  sqlite3_prepare_v2(db, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)", -1, &message_row, nullptr);
  std::string counts;
  long total = 0;
  for (size_t i = 0; i < topics.size(); ++i) {
    const BagTopic& t = topics[i];
    sqlite3_bind_int64(topic_row, 1, static_cast<sqlite3_int64>(i + 1));
    sqlite3_bind_text(topic_row, 2, t.name.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(topic_row, 3, t.type.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_step(topic_row);
    sqlite3_reset(topic_row);
    std::vector<std::vector<unsigned char>> payloads;
    for (const auto& m : t.messages) payloads.push_back(ident::EncodeJointStateCdr(m));
    for (const auto& p : t.raw_payloads) payloads.push_back(p);
    for (size_t k = 0; k < payloads.size(); ++k) {
      // The receive time rosbag2 stores, in the order of the list (so a
      // test can give header stamps out of order).
      sqlite3_bind_int64(message_row, 1, static_cast<sqlite3_int64>(i + 1));
      sqlite3_bind_int64(message_row, 2, static_cast<sqlite3_int64>(1000000000 + 1000000 * k));
      sqlite3_bind_blob(message_row, 3, payloads[k].data(), static_cast<int>(payloads[k].size()), SQLITE_TRANSIENT);
      if (sqlite3_step(message_row) != SQLITE_DONE) throw std::runtime_error("test bag: insert failed");
      sqlite3_reset(message_row);
    }
    total += static_cast<long>(payloads.size());
    counts += fmt::format("    - topic_metadata:\n        name: {}\n        type: {}\n        serialization_format: cdr\n"
                          "        offered_qos_profiles: \"\"\n      message_count: {}\n",
                          t.name, t.type, payloads.size());
  }
  sqlite3_finalize(topic_row);
  sqlite3_finalize(message_row);
  Exec(db, "COMMIT;");
  sqlite3_close(db);
  std::ofstream(folder / "metadata.yaml") << fmt::format(
      "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  duration:\n    nanoseconds: 0\n"
      "  starting_time:\n    nanoseconds_since_epoch: 0\n  message_count: {}\n  topics_with_message_count:\n{}"
      "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n    - {}\n",
      total, counts, db_name);
}

}  // namespace armtune::testing
