// Bags for the tests, written with the libraries robots write them with:
// SQLite and Fast CDR (through EncodeJointStateCdr) for a rosbag2 folder in
// the schema rosbag2 writes, rosbag's own writer for a ROS 1 bag.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ident/joint_state.h"

namespace armtune::testing {

// One topic of a test bag: JointStates (encoded as ROS 2 does), or raw
// payloads of another type.
struct BagTopic {
  std::string name = ident::kDefaultLogTopic;
  std::string type = "sensor_msgs/msg/JointState";
  std::vector<ident::JointStateMessage> messages;       // encoded with EncodeJointStateCdr
  std::vector<std::vector<unsigned char>> raw_payloads;  // written as they are (after the messages)
};

// `folder`/metadata.yaml and `folder`/<folder name>_0.db3.
void WriteRos2Bag(const std::filesystem::path& folder, const std::vector<BagTopic>& topics);
// A ROS 1 .bag with the JointStates of each topic (type sensor_msgs/JointState),
// or, for a topic whose type is std_msgs/String, one string message.
void WriteRos1Bag(const std::filesystem::path& file, const std::vector<BagTopic>& topics);

}  // namespace armtune::testing
