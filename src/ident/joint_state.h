// One sensor_msgs/JointState message as a robot log needs it (SPEC section
// 16), shared by the ROS 2 and the ROS 1 readers. C++17, since ROS 1's
// message headers compile only as C++17 (they use std::allocator<void>::
// rebind, removed in C++20): ros1_bag.cc includes only this.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace armtune::ident {

inline constexpr const char* kDefaultLogTopic = "/joint_states";

// One sensor_msgs/msg/JointState, as far as a log needs it.
struct JointStateMessage {
  std::int64_t sec = 0;       // header.stamp (ROS 2: int32, ROS 1: uint32)
  std::uint32_t nanosec = 0;  // header.stamp, < 1e9
  std::string frame_id;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
  std::int64_t stamp_ns() const { return sec * 1000000000 + std::int64_t{nanosec}; }
};

#ifdef ARMTUNE_HAVE_ROS1_BAGS
// The messages on `topic` of a ROS 1 .bag (on the calling rank); InputError
// for a file that is not one, a missing topic or one of another type.
std::vector<JointStateMessage> ReadRos1JointStates(const std::filesystem::path& path, const std::string& topic);
#endif

}  // namespace armtune::ident
