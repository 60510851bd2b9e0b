// Compiled as C++17 (ident/joint_state.h says why).
#include <rosbag/bag.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>

#include "ident/bag_writer.h"

namespace armtune::testing {

void WriteRos1Bag(const std::filesystem::path& file, const std::vector<BagTopic>& topics) {
  rosbag::Bag bag(file.string(), rosbag::bagmode::Write);
  for (const BagTopic& t : topics) {
    if (t.type == "std_msgs/String") {
      std_msgs::String s;
      s.data = "not a joint state";
      bag.write(t.name, ros::Time(1, 0), s);
      continue;
    }
    uint32_t k = 0;
    for (const ident::JointStateMessage& m : t.messages) {
      sensor_msgs::JointState js;
      js.header.stamp = ros::Time(static_cast<uint32_t>(m.sec), m.nanosec);
      js.header.frame_id = m.frame_id;
      js.name = m.name;
      js.position = m.position;
      js.velocity = m.velocity;
      js.effort = m.effort;
      // rosbag orders by the record time: the list's order (so a test can
      // give header stamps out of order).
      bag.write(t.name, ros::Time(1000 + k / 1000, (k % 1000) * 1000000), js);
      ++k;
    }
  }
  bag.close();
}

}  // namespace armtune::testing
