// Robot logs as robots record them (SPEC section 16): the topic's
// sensor_msgs/JointState messages of a ROS 2 bag (a rosbag2 folder with
// metadata.yaml and sqlite3 .db3 files, the messages CDR-encoded, decoded
// with eProsima Fast CDR, the library ROS 2 itself uses) or of a ROS 1 .bag
// (read with Debian's rosbag library), made into the log of robot_log.h.
//
// Joints are matched by name: the message's joint order may differ from the
// problem's, and differ from message to message. Every problem joint must be
// in every message, and every joint of a message must be a problem joint
// (the log is the arm's, all of it). Header stamps are the time: t =
// (stamp - first stamp) / 1e9 s, strictly increasing. position and effort
// are required, velocity is all messages or none.
//
// A bag is read on rank 0 only; every rank gets the decoded log (its CSV
// text, which reads back to the same bits). The log is named by the sha256
// of that CSV text, so the same data from a bag or from that CSV give the
// same identification report but for the file's name.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "ident/joint_state.h"
#include "ident/robot_log.h"

namespace armtune::ident {

// The messages made into a log in `joints`' order. `source` and `topic`
// name the bag in errors; message k is the k-th (1-based in messages).
RobotLog LogFromJointStates(std::span<const JointStateMessage> messages, const std::vector<std::string>& joints,
                            const std::string& source, const std::string& topic);

// What a log path is: a ROS 2 bag (its folder, its metadata.yaml or one of
// its .db3 files), a ROS 1 .bag, an MCAP file (.mcap, or a bag folder whose
// storage is mcap), or else armtune's CSV.
// An MCAP file is an InputError that says how to convert it. Asked on rank 0.
enum class LogFormat { kCsv, kRos2Bag, kRos1Bag };
LogFormat LogFormatOf(const std::filesystem::path& path);

// Any log: CSV (sha256 of its bytes) or a bag's `topic` (sha256 of the
// decoded log's CSV text, FormatLogCsv). Input errors name the bag, the
// topic, the message or the joint.
RobotLog ReadRobotLog(const std::filesystem::path& path, const std::vector<std::string>& joints,
                      const std::string& topic, std::string* sha256 = nullptr);

// Which bag formats this build reads.
bool ReadsRos2Bags();
bool ReadsRos1Bags();

#ifdef ARMTUNE_HAVE_ROS2_BAGS
// One CDR payload of a sensor_msgs/msg/JointState (the 4-byte encapsulation
// header first, either byte order). A payload that is not one is an
// InputError "<what>: ..."; nothing in it can make the decoder read outside
// it or allocate more than a small multiple of its size.
JointStateMessage DecodeJointStateCdr(std::span<const unsigned char> payload, const std::string& what);
// The payload ROS 2 writes for it (little-endian CDR): the test bags'.
std::vector<unsigned char> EncodeJointStateCdr(const JointStateMessage& m);
// The messages on `topic` of a rosbag2 folder (on the calling rank).
std::vector<JointStateMessage> ReadRos2JointStates(const std::filesystem::path& path, const std::string& topic);
#endif

}  // namespace armtune::ident
