// ROS 1 bags: Debian's rosbag storage library reads the file (chunks,
// compression, index), roscpp's serialization decodes sensor_msgs/JointState.
// Compiled as C++17 (ident/joint_state.h says why).
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/JointState.h>

#include "common/error.h"
#include "ident/joint_state.h"

namespace armtune::ident {

std::vector<JointStateMessage> ReadRos1JointStates(const std::filesystem::path& path, const std::string& topic) {
  const std::string where = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(fmt::format("{}: no such file", where));
  std::vector<JointStateMessage> out;
  try {
    rosbag::Bag bag;
    bag.open(where, rosbag::bagmode::Read);
    rosbag::View all(bag);
    std::set<std::string> topics;
    std::string type;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      topics.insert(c->topic.substr(0, 200));
      if (c->topic == topic) type = c->datatype;
    }
    if (!topics.count(topic))
      throw InputError(fmt::format("{}: no topic {} (the bag has {})", where, topic,
                                   topics.empty() ? std::string("no topics") : fmt::format("{}", fmt::join(topics, ", "))));
    if (type != "sensor_msgs/JointState")
      throw InputError(fmt::format("{}: topic {} carries {}, not sensor_msgs/JointState", where, topic, type.substr(0, 200)));
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& mi : view) {
      const std::string what = fmt::format("{}: topic {}, message {}", where, topic, out.size() + 1);
      if (mi.getDataType() != "sensor_msgs/JointState")
        throw InputError(fmt::format("{}: carries {}, not sensor_msgs/JointState", what, mi.getDataType().substr(0, 200)));
      const sensor_msgs::JointState::ConstPtr js = mi.instantiate<sensor_msgs::JointState>();
      if (!js) throw InputError(fmt::format("{}: not a sensor_msgs/JointState", what));
      JointStateMessage m;
      m.sec = js->header.stamp.sec;
      m.nanosec = js->header.stamp.nsec;
      m.frame_id = js->header.frame_id;
      m.name = js->name;
      m.position = js->position;
      m.velocity = js->velocity;
      m.effort = js->effort;
      out.push_back(std::move(m));
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // rosbag::BagException and roscpp's serialization errors (a truncated
    // or damaged file).
    throw InputError(fmt::format("{}: cannot read it as a ROS 1 bag ({})", where, std::string(e.what()).substr(0, 300)));
  }
  return out;
}

}  // namespace armtune::ident
