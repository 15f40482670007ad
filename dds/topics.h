#pragma once
/// Topics, partitions and QoS of aquapath over DDS, in one place (STYLE.md). See docs/dds.md.

#include <string>

namespace aquapath::dds {

/// Topic names: one per IDL type. The medium's (one per frame type, "aquapath/<type>") are bound
/// to their types in idl/registry.h's list (wire::binding_of<T>().topic); the out-of-band ones:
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

/// Partitions name the medium and the out-of-band channels of one run.
inline std::string modem_tx(const std::string& run) { return run + "/modem/tx"; }
inline std::string modem_rx(const std::string& run, unsigned node) { return run + "/modem/rx/" + std::to_string(node); }
/// In a secure run (deploy/run.sh --secure) each node transmits on a partition of its own, which
/// only its identity may write: the emulator then knows who sent a frame, whatever its src says.
inline std::string modem_tx_of(const std::string& run, unsigned node) {
  return run + "/modem/tx/" + std::to_string(node);
}
inline std::string ctl(const std::string& run) { return run + "/ctl"; }
/// The steps for one node: a partition of its own, so no process decodes the others' steps.
inline std::string ctl_node(const std::string& run, unsigned node) { return run + "/ctl/" + std::to_string(node); }
inline std::string truth(const std::string& run) { return run + "/truth"; }

}  // namespace aquapath::dds
