// Robot logs from bags (SPEC section 16). A simulated PUMA 560 run (the
// committed closed-loop log of the identification example) is written as a
// ROS 2 bag (SQLite + Fast CDR, rosbag2's schema) and as a ROS 1 bag
// (rosbag's writer), its joints in another order than the URDF's, and read
// back to the CSV's numbers bit for bit. The CDR decoder is checked against
// payloads built byte by byte from the CDR rules (independent of Fast CDR),
// and every damaged input is exit 2 naming the bag, the topic or the joint.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "ident/bag_writer.h"
#include "ident/robot_bag.h"
#include "io/sha256.h"
#include "problem/problem_file.h"
#include "support/run_cli.h"

namespace armtune::ident {
namespace {

namespace fs = std::filesystem;
using armtune::testing::BagTopic;
using armtune::testing::RunArmtune;

const fs::path kSrc = ARMTUNE_SOURCE_DIR;
const fs::path kRun1 = kSrc / "results/identification-puma560/run1.csv";
const fs::path kRun2 = kSrc / "results/identification-puma560/run2.csv";

// The log's rows as JointStates stamped from a 2023 epoch, the joints in
// `order` (indices into the log's joints), rotated by one more every 1000
// messages so that the order also changes within the bag.
std::vector<JointStateMessage> MessagesOf(const RobotLog& log, std::vector<int> order) {
  std::vector<JointStateMessage> out;
  const std::int64_t epoch = 1700000000;
  for (long k = 0; k < log.samples(); ++k) {
    if (k > 0 && k % 1000 == 0) std::rotate(order.begin(), order.begin() + 1, order.end());
    JointStateMessage m;
    const std::int64_t ns = std::llround(log.t[k] * 1e9);
    m.sec = epoch + ns / 1000000000;
    m.nanosec = static_cast<std::uint32_t>(ns % 1000000000);
    m.frame_id = "base_link";
    for (int j : order) {
      m.name.push_back(log.joints[static_cast<size_t>(j)]);
      m.position.push_back(log.q(k, j));
      m.effort.push_back(log.tau(k, j));
      if (log.has_rates()) m.velocity.push_back(log.dq(k, j));
    }
    out.push_back(std::move(m));
  }
  return out;
}

bool SameBits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<size_t>(a.size())) == 0;
}

class RobotBag : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / fmt::format("armtune-bag-{}", getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    fs::create_symlink(kSrc / "problems", dir_ / "problems");
    joints_ = LoadProblemFile(kSrc / "problems/puma560-drives.toml").joint_names();
    csv_ = ReadLogCsv(kRun1, joints_);
    order_ = {3, 0, 5, 1, 4, 2};
    messages_ = MessagesOf(csv_, order_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  BagTopic Topic(std::vector<JointStateMessage> m, std::string name = kDefaultLogTopic) const {
    BagTopic t;
    t.name = std::move(name);
    t.messages = std::move(m);
    return t;
  }
  // `armtune identify` on `log` (relative to dir_): exit 2, the message holding `expected`, nothing written.
  void ExpectInputError(const std::string& log, const std::string& expected, const std::string& extra = "") {
    const auto r = RunArmtune(fmt::format("identify --problem problems/puma560-drives.toml --log '{}' {} --out id", log, extra),
                              dir_);
    EXPECT_EQ(r.status, 2) << log << ": " << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << "expected \"" << expected << "\" in: " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "id"));
  }
  fs::path dir_;
  std::vector<std::string> joints_;
  RobotLog csv_;
  std::vector<int> order_;
  std::vector<JointStateMessage> messages_;
};

#ifdef ARMTUNE_HAVE_ROS2_BAGS
TEST_F(RobotBag, ARos2BagReadsToTheCsvLogBitForBitWhateverTheJointOrder) {
  testing::WriteRos2Bag(dir_ / "run1", {Topic(messages_)});
  for (const fs::path p : {dir_ / "run1", dir_ / "run1/metadata.yaml", dir_ / "run1/run1_0.db3"}) {
    std::string sha;
    const RobotLog bag = ReadRobotLog(p, joints_, kDefaultLogTopic, &sha);
    ASSERT_EQ(bag.samples(), csv_.samples()) << p;
    EXPECT_TRUE(SameBits(bag.q, csv_.q)) << p;
    EXPECT_TRUE(SameBits(bag.tau, csv_.tau)) << p;
    // The CSV's times are whole milliseconds; stamps in nanoseconds divided
    // by 1e9 (one rounding) give the same doubles as the CSV's decimals.
    EXPECT_TRUE(SameBits(bag.t, csv_.t)) << p;
    EXPECT_FALSE(bag.has_rates());
    EXPECT_EQ(sha, Sha256Hex(FormatLogCsv(csv_))) << "a bag is named by its decoded log's CSV text";
  }
  // Velocities, when the messages have them, become dq.
  RobotLog with_rates = csv_;
  with_rates.dq = csv_.q * 3.0 - csv_.tau;
  testing::WriteRos2Bag(dir_ / "rates", {Topic(MessagesOf(with_rates, order_))});
  const RobotLog bag = ReadRobotLog(dir_ / "rates", joints_, kDefaultLogTopic);
  ASSERT_TRUE(bag.has_rates());
  EXPECT_TRUE(SameBits(bag.dq, with_rates.dq));
}

TEST_F(RobotBag, IdentifyFromABagGivesTheReportOfTheCsvAndVerifies) {
  const RobotLog second = ReadLogCsv(kRun2, joints_);
  testing::WriteRos2Bag(dir_ / "run1", {Topic(messages_)});
  testing::WriteRos2Bag(dir_ / "run2", {Topic(MessagesOf(second, {5, 4, 3, 2, 1, 0}))});
  auto r = RunArmtune(fmt::format("identify --problem problems/puma560-drives.toml --log '{}' --validate '{}' --out csv "
                                  "--no-figures",
                                  kRun1.string(), kRun2.string()),
                      dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunArmtune("identify --problem problems/puma560-drives.toml --log run1 --validate run2 --out bag --no-figures", dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  auto load = [&](const char* folder) { return nlohmann::json::parse(std::ifstream(dir_ / folder / "report.json")); };
  nlohmann::json from_csv = load("csv"), from_bag = load("bag");
  EXPECT_EQ(from_bag["log"]["topic"], "/joint_states");
  EXPECT_EQ(from_bag["log"]["source"], "run1");
  EXPECT_EQ(from_bag["log"]["sha256"], Sha256Hex(FormatLogCsv(csv_)));
  EXPECT_FALSE(from_csv["log"].contains("topic"));
  for (auto* j : {&from_csv, &from_bag}) {
    (*j)["log"].erase("source"), (*j)["log"].erase("sha256"), (*j)["log"].erase("topic");
    (*j)["validation"].erase("source"), (*j)["validation"].erase("sha256");
  }
  // The committed run2.csv states its run (the closed-loop replay); a bag
  // states none.
  EXPECT_TRUE(from_csv.contains("replay"));
  EXPECT_FALSE(from_bag.contains("replay"));
  from_csv.erase("replay");
  // Every other entry, every number of the fit and of the validation included.
  for (const auto& [key, value] : from_csv.items()) EXPECT_EQ(from_bag[key], value) << key;
  EXPECT_EQ(from_bag.size(), from_csv.size());
  r = RunArmtune("verify bag/report.json", dir_);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  // Another bag under the log's name: refused, naming it.
  fs::remove_all(dir_ / "run2");
  testing::WriteRos2Bag(dir_ / "run2", {Topic(messages_)});
  r = RunArmtune("verify bag/report.json", dir_);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.err.find("run2 is not the validation the report was made from"), std::string::npos) << r.err;
}

TEST_F(RobotBag, ADamagedOrWrongRos2BagIsExitTwoNamingTheBagTopicOrJoint) {
  std::vector<JointStateMessage> few(messages_.begin(), messages_.begin() + 400);
  // A topic of another type under the name.
  BagTopic strings;
  strings.type = "std_msgs/msg/String";
  strings.raw_payloads = {{0, 1, 0, 0, 3, 0, 0, 0, 'h', 'i', 0}};
  testing::WriteRos2Bag(dir_ / "strings", {strings});
  ExpectInputError("strings", "topic /joint_states carries std_msgs/msg/String, not sensor_msgs/msg/JointState");
  // No such topic; and the topic named with --topic.
  testing::WriteRos2Bag(dir_ / "other", {Topic(messages_, "/arm/joint_states")});
  ExpectInputError("other", "no topic /joint_states (the bag has /arm/joint_states)");
  const auto ok = RunArmtune("identify --problem problems/puma560-drives.toml --log other --topic /arm/joint_states "
                             "--out id --no-figures",
                             dir_);
  EXPECT_EQ(ok.status, 0) << ok.err;
  fs::remove_all(dir_ / "id");
  // The topic, without messages.
  testing::WriteRos2Bag(dir_ / "empty", {Topic({})});
  ExpectInputError("empty", "empty (topic /joint_states): no sensor_msgs/JointState messages on the topic");
  // A joint missing from a message; a joint the arm does not have.
  std::vector<JointStateMessage> missing = few;
  const std::string lost = missing[9].name[2];
  missing[9].name.erase(missing[9].name.begin() + 2);
  missing[9].position.erase(missing[9].position.begin() + 2);
  missing[9].effort.erase(missing[9].effort.begin() + 2);
  testing::WriteRos2Bag(dir_ / "missing", {Topic(missing)});
  ExpectInputError("missing", fmt::format("missing (topic /joint_states): message 10: no joint '{}'", lost));
  std::vector<JointStateMessage> extra = few;
  extra[3].name.push_back("gripper_finger");
  extra[3].position.push_back(0.0);
  extra[3].effort.push_back(0.0);
  testing::WriteRos2Bag(dir_ / "extra", {Topic(extra)});
  ExpectInputError("extra", "message 4: joint 'gripper_finger' is not a joint of the problem's arm");
  // Stamps that go back.
  std::vector<JointStateMessage> back = few;
  std::swap(back[5].nanosec, back[6].nanosec);
  testing::WriteRos2Bag(dir_ / "back", {Topic(back)});
  ExpectInputError("back", "message 7: its header stamp 1700000000.005000000 s is not after the previous message's "
                           "1700000000.006000000 s");
  // A truncated storage file: SQLite's check finds it.
  testing::WriteRos2Bag(dir_ / "cut", {Topic(messages_)});
  const fs::path db3 = dir_ / "cut/cut_0.db3";
  fs::resize_file(db3, fs::file_size(db3) / 2);
  ExpectInputError("cut", "cut_0.db3: ");
  // A storage file that is not SQLite.
  fs::create_directories(dir_ / "text");
  testing::WriteRos2Bag(dir_ / "text", {Topic(few)});
  std::ofstream(dir_ / "text/text_0.db3") << "t,q1\n0,0\n";
  ExpectInputError("text", "text_0.db3: ");
  // A payload that is not CDR.
  BagTopic junk = Topic(few);
  junk.raw_payloads = {{0, 1, 0, 0, 0xff, 0xff}};
  testing::WriteRos2Bag(dir_ / "junk", {junk});
  ExpectInputError("junk", "junk_0.db3: topic /joint_states, message 401: not a sensor_msgs/msg/JointState CDR payload");
  // MCAP storage and a folder without metadata.
  fs::create_directories(dir_ / "mcap");
  std::ofstream(dir_ / "mcap/metadata.yaml") << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n"
                                                "  relative_file_paths: [mcap_0.mcap]\n";
  ExpectInputError("mcap", "ros2 bag convert");
  std::ofstream(dir_ / "run.mcap") << "\x89MCAP0\r\n";
  ExpectInputError("run.mcap", "ros2 bag convert");
  fs::create_directories(dir_ / "nometa");
  ExpectInputError("nometa", "nometa/metadata.yaml: no such file");
}

// [task] reference = "log": the logged q(t) is the tracking path. The bag of
// the PUMA run (joints reordered) and a csv reference file of the same rows,
// written here from the CSV log, give the same simulation byte for byte.
TEST_F(RobotBag, ALogReferenceTracksTheLoggedPathAsItsCsvFileDoes) {
  testing::WriteRos2Bag(dir_ / "p/run1", {Topic(messages_)});
  fs::create_symlink(kSrc / "problems/arms", dir_ / "p/arms");
  std::string rows = "t,q1,q2,q3,q4,q5,q6\n";
  for (long k = 0; k < csv_.samples(); ++k) {
    rows += fmt::format("{:.17g}", csv_.t[k] - csv_.t[0]);
    for (int j = 0; j < 6; ++j) rows += fmt::format(",{:.17g}", csv_.q(k, j));
    rows += "\n";
  }
  std::ofstream(dir_ / "p/path.csv") << rows;
  std::ifstream in(kSrc / "problems/puma560-drives.toml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string qf = "qf = [\"pi/3\", \"-pi/6\", \"pi/2\", \"pi/4\", \"-pi/4\", \"pi/6\"]\n";
  ASSERT_NE(text.find(qf), std::string::npos);
  auto with = [&](const std::string& task) {
    std::string t = text;
    t.replace(t.find(qf), qf.size(), task);
    return t;
  };
  std::ofstream(dir_ / "p/log.toml") << with("reference = \"log\"\nlog = \"run1\"\n");
  std::ofstream(dir_ / "p/csv.toml") << with("reference = \"csv\"\nfile = \"path.csv\"\n");
  const auto a = RunArmtune("simulate --problem p/log.toml --json --no-figures --out a", dir_);
  ASSERT_EQ(a.status, 0) << a.err;
  const auto b = RunArmtune("simulate --problem p/csv.toml --json --no-figures --out b", dir_);
  ASSERT_EQ(b.status, 0) << b.err;
  nlohmann::json ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(ja["metrics"], jb["metrics"]);
  EXPECT_EQ(ja["rhs_evals"], jb["rhs_evals"]);
  auto bytes = [&](const fs::path& f) {
    std::ifstream i(f, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(i)), {});
  };
  int compared = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "a"))
    if (e.path().extension() == ".csv") {
      EXPECT_EQ(bytes(e.path()), bytes(dir_ / "b" / e.path().filename())) << e.path().filename();
      ++compared;
    }
  EXPECT_GT(compared, 0);
  // The path moves: it is not the step to qf.
  EXPECT_GT(ja["metrics"]["rms_error"].get<double>(), 0.0);
  // A log reference's own errors name the key.
  std::ofstream(dir_ / "p/bad.toml") << with("reference = \"log\"\nlog = \"run1\"\nlog_topic = \"/nothing\"\n");
  auto r = RunArmtune("simulate --problem p/bad.toml --json --no-figures --out c", dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("[task] log = \"run1\": "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no topic /nothing"), std::string::npos) << r.err;
  std::ofstream(dir_ / "p/bad2.toml") << with(qf + "log = \"run1\"\n");
  r = RunArmtune("simulate --problem p/bad2.toml --json --no-figures --out c", dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("log is read only with reference = \"log\""), std::string::npos) << r.err;
}

// A CDR payload built byte by byte from the rules (OMG CDR, as ROS 2 writes
// it): a 4-byte encapsulation header, then every primitive aligned to its
// size counted from the end of the header, strings as a uint32 length that
// counts the terminating NUL, sequences as a uint32 count.
struct CdrBytes {
  bool little = true;
  std::vector<unsigned char> b;
  void Align(size_t n) {
    while ((b.size() - 4) % n) b.push_back(0);
  }
  template <class T>
  void Put(T v) {
    Align(sizeof(T));
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    if (!little) std::reverse(raw, raw + sizeof(T));
    b.insert(b.end(), raw, raw + sizeof(T));
  }
  void Str(const std::string& s) {
    Put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    b.insert(b.end(), s.begin(), s.end());
    b.push_back(0);
  }
  void Doubles(const std::vector<double>& v) {
    Put<std::uint32_t>(static_cast<std::uint32_t>(v.size()));
    for (double x : v) Put(x);
  }
  static CdrBytes Of(const JointStateMessage& m, bool little) {
    CdrBytes c;
    c.little = little;
    c.b = {0, static_cast<unsigned char>(little ? 1 : 0), 0, 0};
    c.Put<std::int32_t>(static_cast<std::int32_t>(m.sec));
    c.Put<std::uint32_t>(m.nanosec);
    c.Str(m.frame_id);
    c.Put<std::uint32_t>(static_cast<std::uint32_t>(m.name.size()));
    for (const auto& n : m.name) c.Str(n);
    c.Doubles(m.position);
    c.Doubles(m.velocity);
    c.Doubles(m.effort);
    return c;
  }
};

JointStateMessage Sample() {
  JointStateMessage m;
  m.sec = 1700000123;
  m.nanosec = 456789012;
  m.frame_id = "odd";  // 3 characters + NUL: the name count lands aligned
  m.name = {"shoulder_pan_joint", "j2", "elbow"};
  m.position = {0.1, -2.5e-300, 3.0};
  m.velocity = {};
  m.effort = {1e300, -0.0, 42.0};
  return m;
}

void ExpectSame(const JointStateMessage& a, const JointStateMessage& b) {
  EXPECT_EQ(a.sec, b.sec);
  EXPECT_EQ(a.nanosec, b.nanosec);
  EXPECT_EQ(a.frame_id, b.frame_id);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.velocity, b.velocity);
  EXPECT_EQ(a.effort, b.effort);
}

TEST(JointStateCdr, TheCodecIsTheCdrLayoutByteForByteInEitherByteOrder) {
  const JointStateMessage m = Sample();
  const CdrBytes le = CdrBytes::Of(m, true), be = CdrBytes::Of(m, false);
  const std::vector<unsigned char> encoded = EncodeJointStateCdr(m);
  EXPECT_EQ(encoded.size(), le.b.size());
  for (size_t i = 0; i < std::min(encoded.size(), le.b.size()); ++i)
    ASSERT_EQ(encoded[i], le.b[i]) << "byte " << i;
  ExpectSame(DecodeJointStateCdr(le.b, "le"), m);
  ExpectSame(DecodeJointStateCdr(be.b, "be"), m);
  JointStateMessage frame = m;
  frame.frame_id = "world_frame";  // another length: other padding before the doubles
  frame.velocity = {1.0, 2.0, 3.0};
  const std::vector<unsigned char> encoded2 = EncodeJointStateCdr(frame), expected2 = CdrBytes::Of(frame, true).b;
  EXPECT_EQ(encoded2.size(), expected2.size());
  for (size_t i = 0; i < std::min(encoded2.size(), expected2.size()); ++i)
    ASSERT_EQ(encoded2[i], expected2[i]) << "byte " << i;
  ExpectSame(DecodeJointStateCdr(CdrBytes::Of(frame, false).b, "be"), frame);
}

TEST(JointStateCdr, DamagedPayloadsAreInputErrorsNeverACrash) {
  const std::vector<unsigned char> good = EncodeJointStateCdr(Sample());
  long refused = 0, decoded = 0;
  auto attempt = [&](const std::vector<unsigned char>& p) {
    try {
      DecodeJointStateCdr(p, "payload");
      ++decoded;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("payload: ", 0), 0u) << e.what();
      ++refused;
    }
  };
  for (size_t n = 0; n < good.size(); ++n) attempt({good.begin(), good.begin() + static_cast<long>(n)});
  EXPECT_EQ(refused, static_cast<long>(good.size())) << "every truncation is refused";
  std::mt19937 rng(7);
  for (int i = 0; i < 20000; ++i) {
    std::vector<unsigned char> p = good;
    for (int k = 0; k < 1 + i % 4; ++k) p[rng() % p.size()] = static_cast<unsigned char>(rng());
    attempt(p);
  }
  // Huge counts: a sequence or string length of 2^32 - 1 is refused without allocating it.
  std::vector<unsigned char> huge = good;
  for (size_t at : {size_t{12}, size_t{20}}) {
    std::fill(huge.begin() + static_cast<long>(at), huge.begin() + static_cast<long>(at) + 4, 0xff);
    attempt(huge);
  }
  EXPECT_GT(refused, static_cast<long>(good.size()));
  EXPECT_GT(decoded, 0);
  // A NUL inside a name (well-formed CDR, but no C string): refused, naming it.
  JointStateMessage nul = Sample();
  nul.name[1] = std::string("j\0x", 3);
  try {
    DecodeJointStateCdr(CdrBytes::Of(nul, true).b, "p");
    ADD_FAILURE() << "a name with a NUL decoded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joint name 2 holds a NUL character"), std::string::npos) << e.what();
  }
}
#endif

#ifdef ARMTUNE_HAVE_ROS1_BAGS
TEST_F(RobotBag, ARos1BagReadsToTheCsvLogBitForBit) {
  testing::WriteRos1Bag(dir_ / "run1.bag", {Topic(messages_)});
  std::string sha;
  const RobotLog bag = ReadRobotLog(dir_ / "run1.bag", joints_, kDefaultLogTopic, &sha);
  ASSERT_EQ(bag.samples(), csv_.samples());
  EXPECT_TRUE(SameBits(bag.q, csv_.q));
  EXPECT_TRUE(SameBits(bag.tau, csv_.tau));
  EXPECT_TRUE(SameBits(bag.t, csv_.t));
  EXPECT_EQ(sha, Sha256Hex(FormatLogCsv(csv_)));
  // The same report as the CSV's, but for the log's name.
  auto r = RunArmtune(fmt::format("identify --problem problems/puma560-drives.toml --log '{}' --out csv --no-figures",
                                  kRun1.string()),
                      dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunArmtune("identify --problem problems/puma560-drives.toml --log run1.bag --out bag --no-figures", dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  nlohmann::json a = nlohmann::json::parse(std::ifstream(dir_ / "csv/report.json"));
  nlohmann::json b = nlohmann::json::parse(std::ifstream(dir_ / "bag/report.json"));
  for (auto* j : {&a, &b}) {
    (*j)["log"].erase("source"), (*j)["log"].erase("sha256"), (*j)["log"].erase("topic");
    (*j)["validation"].erase("source");  // "<log> (its last 25 %)"
  }
  EXPECT_EQ(a, b);
  EXPECT_EQ(RunArmtune("verify bag/report.json", dir_).status, 0);
}

TEST_F(RobotBag, ADamagedOrWrongRos1BagIsExitTwoNamingTheBagTopicOrJoint) {
  std::vector<JointStateMessage> few(messages_.begin(), messages_.begin() + 400);
  BagTopic strings;
  strings.type = "std_msgs/String";
  testing::WriteRos1Bag(dir_ / "strings.bag", {strings});
  ExpectInputError("strings.bag", "topic /joint_states carries std_msgs/String, not sensor_msgs/JointState");
  testing::WriteRos1Bag(dir_ / "other.bag", {Topic(few, "/arm/joint_states")});
  ExpectInputError("other.bag", "no topic /joint_states (the bag has /arm/joint_states)");
  std::vector<JointStateMessage> back = few;
  std::swap(back[5].nanosec, back[6].nanosec);
  testing::WriteRos1Bag(dir_ / "back.bag", {Topic(back)});
  ExpectInputError("back.bag", "back.bag (topic /joint_states): message 7: its header stamp");
  testing::WriteRos1Bag(dir_ / "cut.bag", {Topic(messages_)});
  fs::resize_file(dir_ / "cut.bag", fs::file_size(dir_ / "cut.bag") / 2);
  ExpectInputError("cut.bag", "cut.bag: cannot read it as a ROS 1 bag");
  std::ofstream(dir_ / "text.bag") << "not a bag\n";
  ExpectInputError("text.bag", "text.bag: cannot read it as a ROS 1 bag");
}
#endif

}  // namespace
}  // namespace armtune::ident
