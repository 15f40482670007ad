#pragma once
/// Topics, channels and QoS of aquapath over DDS, in one place (STYLE.md). See docs/dds.md.

#include <string>

namespace aquapath::dds {

/// The types' names: one per IDL type, "aquapath/<type>". The medium's (one per frame type) are
/// bound to their types in idl/registry.h's list (wire::binding_of<T>().topic); the out-of-band
/// ones below. On the wire each is a topic per channel: channel_topic() below.
namespace topic {
constexpr const char* kStepRequest = "aquapath/StepRequest";
constexpr const char* kStepReply = "aquapath/StepReply";
constexpr const char* kNodeHello = "aquapath/NodeHello";
constexpr const char* kRunOrder = "aquapath/RunOrder";
constexpr const char* kSensorResult = "aquapath/SensorResult";
constexpr const char* kRobotResult = "aquapath/RobotResult";
constexpr const char* kPlannerResult = "aquapath/PlannerResult";
constexpr const char* kLinkStats = "aquapath/LinkStats";
}  // namespace topic

/// The channels of one run: the medium and the out-of-band ones. A channel is a path
/// "<run>/modem/rx/3"; the DDS topic of type T on it is "aquapath/<run>/modem/rx/3/T"
/// (channel_topic), in no partition (issue 10: the discovery server relays an endpoint to the
/// processes with endpoints on its topic, so every node's own topics stay between it and the
/// emulator, instead of going to every process as one topic in many partitions did).
inline std::string modem_tx(const std::string& run) { return run + "/modem/tx"; }
inline std::string modem_rx(const std::string& run, unsigned node) { return run + "/modem/rx/" + std::to_string(node); }
/// In a secure run (deploy/run.sh --secure) each node transmits on a channel of its own, which
/// only its identity may write: the emulator then knows who sent a frame, whatever its src says.
inline std::string modem_tx_of(const std::string& run, unsigned node) {
  return run + "/modem/tx/" + std::to_string(node);
}
inline std::string ctl(const std::string& run) { return run + "/ctl"; }
/// The steps for one node: a channel of its own, so no process decodes the others' steps.
inline std::string ctl_node(const std::string& run, unsigned node) { return run + "/ctl/" + std::to_string(node); }
inline std::string truth(const std::string& run) { return run + "/truth"; }

/// The DDS topic of `topic` ("aquapath/T") on channel `channel` ("<run>/a/b"): "aquapath/<run>/a/b/T".
inline std::string channel_topic(const std::string& topic, const std::string& channel) {
  const auto slash = topic.rfind('/');
  return "aquapath/" + channel + "/" + (slash == std::string::npos ? topic : topic.substr(slash + 1));
}

/// ROS 2 naming (deploy/run.sh --ros2, AQUAPATH_ROS2=1; docs/dds.md, "ROS 2 names"). ROS 2's
/// topics start with "rt/": type "aquapath/T" on channel "<run>/a/b" is topic "rt/<run>/a/b/T"
/// (ROS 2 shows "/<run>/a/b/T"), in no partition. A
/// path token that starts with a digit (a node id) gets an "n" in front, because ROS 2 names may
/// not have such tokens: "<run>/modem/rx/3" gives "rt/<run>/modem/rx/n3/DepthUpdate".
inline std::string ros2_topic(const std::string& topic, const std::string& channel) {
  std::string out = "rt";
  std::size_t begin = 0;
  while (begin <= channel.size()) {
    std::size_t end = channel.find('/', begin);
    if (end == std::string::npos) end = channel.size();
    const std::string token = channel.substr(begin, end - begin);
    if (!token.empty()) out += (token[0] >= '0' && token[0] <= '9' ? "/n" : "/") + token;
    begin = end + 1;
  }
  const auto slash = topic.rfind('/');
  return out + "/" + (slash == std::string::npos ? topic : topic.substr(slash + 1));
}
/// The ROS 2 name of an IDL type: "aquapath::X" (fastddsgen's name) becomes
/// "aquapath::msg::dds_::X_", the name rosidl gives the message aquapath/msg/X.
inline std::string ros2_type(const std::string& type) {
  const auto colons = type.rfind("::");
  if (colons == std::string::npos) return type + "_";
  return type.substr(0, colons) + "::msg::dds_::" + type.substr(colons + 2) + "_";
}

}  // namespace aquapath::dds
