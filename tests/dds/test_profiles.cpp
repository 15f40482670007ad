// XML profiles honoured (issue 11 item 1), the network from the environment (item 2) and ROS 2
// names (item 6): a value of the XML default profiles (FASTRTPS_DEFAULT_PROFILES_FILE, as
// deploy/run.sh sets it) reaches the participant and its endpoints, and is seen by another
// participant's discovery; what the protocol needs stays set whatever the profile says.

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

#include "aquapathPubSubTypes.h"
#include "dds/discovery_probe.h"
#include "dds/initial_peers.h"
#include "dds/participant.h"
#include "dds/topics.h"

namespace aquapath::dds {
namespace {

// Written and named in the environment before the first participant of this process: Fast DDS
// reads FASTRTPS_DEFAULT_PROFILES_FILE once. Values differ from Fast DDS' defaults (lease 20 s,
// heartbeat 3 s, reader response 5 ms, 256 initial peer ids), and the profile asks for what the
// protocol forbids (best effort, volatile, keep last 1).
const std::string kProfilePath = "/tmp/aquapath-test-profiles-" + std::to_string(getpid()) + ".xml";
const bool kProfileWritten = [] {
  std::ofstream(kProfilePath) << R"(<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>profile_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <maxInitialPeersRange>33</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="test_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>7</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <userTransports><transport_id>profile_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <data_writer profile_name="test_writer" is_default_profile="true">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <times><heartbeatPeriod><sec>1</sec><nanosec>500000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="test_reader" is_default_profile="true">
      <qos><durability><kind>VOLATILE</kind></durability></qos>
      <times><heartbeatResponseDelay><sec>0</sec><nanosec>7000000</nanosec></heartbeatResponseDelay></times>
    </data_reader>
  </profiles>
</dds>
)";
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", kProfilePath.c_str(), 1);
  unsetenv("AQUAPATH_PARTICIPANTS");
  return true;
}();

// A domain of its own per process (the system tests use 100-219).
int test_domain() { return 220 + static_cast<int>(getpid() % 12); }

double seconds(const eprosima::fastrtps::Duration_t& d) { return d.seconds + d.nanosec * 1e-9; }

TEST(Profiles, TheXmlDefaultsReachTheParticipantAndItsEndpoints) {
  ASSERT_TRUE(kProfileWritten);
  Participant p(test_domain(), "profiles-test", NetworkConfig{});
  const auto qos = p.get()->get_qos();
  EXPECT_NEAR(seconds(qos.wire_protocol().builtin.discovery_config.leaseDuration), 7.0, 1e-9);
  EXPECT_NEAR(seconds(qos.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod), 1.0, 1e-9);
  // The profile's transport is kept (no interface given): its initial peers range is 33, not ours.
  ASSERT_EQ(qos.transport().user_transports.size(), 1u);
  auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      qos.transport().user_transports.front());
  ASSERT_TRUE(udp);
  EXPECT_EQ(udp->maxInitialPeersRange, 33u);
  EXPECT_FALSE(qos.transport().use_builtin_transports);

  fdds::DataWriter* w = p.writer<aquapath::RunOrderPubSubType>(topic::kRunOrder, "profiles-test/ctl");
  const auto wq = w->get_qos();
  EXPECT_NEAR(seconds(wq.reliable_writer_qos().times.heartbeatPeriod), 1.5, 1e-9);  // the profile's
  EXPECT_EQ(wq.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);                 // the protocol's
  EXPECT_EQ(wq.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(wq.history().kind, fdds::KEEP_LAST_HISTORY_QOS);  // bounded: participant.h's depths
  EXPECT_EQ(wq.history().depth, kWriterHistory);
  Inbox<aquapath::RunOrder> inbox;
  fdds::DataReader* r = p.reader<aquapath::RunOrderPubSubType>(topic::kRunOrder, "profiles-test/ctl", inbox);
  const auto rq = r->get_qos();
  EXPECT_NEAR(seconds(rq.reliable_reader_qos().times.heartbeatResponseDelay), 0.007, 1e-9);
  EXPECT_EQ(rq.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(rq.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(rq.history().kind, fdds::KEEP_ALL_HISTORY_QOS);  // the inbox takes every sample
  p.close();
}

TEST(Profiles, AnotherParticipantSeesTheProfilesLease) {
  ASSERT_TRUE(kProfileWritten);
  DiscoveryProbe probe;
  const std::string name = "profiles-lease-" + std::to_string(getpid());
  Participant observer(test_domain(), "observer", NetworkConfig{}, &probe);
  Participant p(test_domain(), name, NetworkConfig{});
  const std::string expected = name + " lease_s=7 locators=127.0.0.1";
  const bool seen = probe.wait([&](const DiscoveryProbe::Seen& s) { return s.participants.count(expected) > 0; },
                               std::chrono::seconds(10));
  EXPECT_TRUE(seen) << "no participant '" << expected << "' discovered in 10 s";
}

TEST(Profiles, AnInterfaceReplacesTheProfilesTransport) {
  ASSERT_TRUE(kProfileWritten);
  NetworkConfig net;
  net.interface = "127.0.0.1";
  Participant p(test_domain(), "profiles-interface", net);
  const auto qos = p.get()->get_qos();
  ASSERT_EQ(qos.transport().user_transports.size(), 1u);
  auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      qos.transport().user_transports.front());
  ASSERT_TRUE(udp);
  // Ours (dds/initial_peers.h), not the profile's 33: every id of the domain whose ports fit (256
  // up to domain 230, 188 on this test's domain 231).
  EXPECT_EQ(udp->maxInitialPeersRange, participant_ids_with_ports(qos.wire_protocol().port, test_domain()));
  EXPECT_GT(udp->maxInitialPeersRange, 33u);
  ASSERT_EQ(udp->interfaceWhiteList.size(), 1u);
  EXPECT_EQ(udp->interfaceWhiteList.front(), "127.0.0.1");
  EXPECT_NEAR(seconds(qos.wire_protocol().builtin.discovery_config.leaseDuration), 7.0, 1e-9);  // still the profile's
}

TEST(Topics, EveryChannelIsATopicOfItsOwn) {
  EXPECT_EQ(channel_topic("aquapath/DepthUpdate", "aq1/modem/tx"), "aquapath/aq1/modem/tx/DepthUpdate");
  EXPECT_EQ(channel_topic("aquapath/DepthUpdate", "aq1/modem/rx/3"), "aquapath/aq1/modem/rx/3/DepthUpdate");
  EXPECT_EQ(channel_topic(topic::kStepRequest, ctl_node("aq1", 65534)), "aquapath/aq1/ctl/65534/StepRequest");
  EXPECT_EQ(channel_topic(topic::kRobotResult, truth("aq1")), "aquapath/aq1/truth/RobotResult");
}

/// A participant with `net` writes DepthUpdate on run `run`'s modem/rx/3 and modem/tx channels; a
/// second participant (a DDS tool) must discover both writers as `rx` and `tx` ("TOPIC TYPE
/// partitions=...", DiscoveryProbe's form) within 10 s.
void expect_a_tool_discovers(const NetworkConfig& net, const std::string& run, const std::string& rx,
                             const std::string& tx) {
  ASSERT_TRUE(kProfileWritten);
  DiscoveryProbe probe;
  Participant observer(test_domain(), "observer", NetworkConfig{}, &probe);
  Participant p(test_domain(), "names-test", net);
  p.writer<aquapath::DepthUpdatePubSubType>("aquapath/DepthUpdate", modem_rx(run, 3));
  p.writer<aquapath::DepthUpdatePubSubType>("aquapath/DepthUpdate", modem_tx(run));
  const bool seen =
      probe.wait([&](const DiscoveryProbe::Seen& s) { return s.writers.count(rx) > 0 && s.writers.count(tx) > 0; },
                 std::chrono::seconds(10));
  EXPECT_TRUE(seen) << "writers '" << rx << "' and '" << tx << "' not discovered in 10 s";
}

TEST(Topics, ADdsToolDiscoversTheChannelTopicsWithoutPartitions) {
  const std::string run = "t" + std::to_string(getpid());
  expect_a_tool_discovers(NetworkConfig{}, run,
                          "aquapath/" + run + "/modem/rx/3/DepthUpdate aquapath::DepthUpdate partitions=",
                          "aquapath/" + run + "/modem/tx/DepthUpdate aquapath::DepthUpdate partitions=");
}

TEST(Ros2, TopicAndTypeNamesFollowRos2Conventions) {
  EXPECT_EQ(ros2_topic("aquapath/DepthUpdate", "aq1/modem/tx"), "rt/aq1/modem/tx/DepthUpdate");
  EXPECT_EQ(ros2_topic("aquapath/DepthUpdate", "aq1/modem/rx/3"), "rt/aq1/modem/rx/n3/DepthUpdate");
  EXPECT_EQ(ros2_topic("aquapath/StepRequest", "aq1/ctl/65534"), "rt/aq1/ctl/n65534/StepRequest");
  EXPECT_EQ(ros2_topic("aquapath/RobotResult", "aq1/truth"), "rt/aq1/truth/RobotResult");
  EXPECT_EQ(ros2_type("aquapath::DepthUpdate"), "aquapath::msg::dds_::DepthUpdate_");
}

TEST(Ros2, ADdsToolDiscoversTheRos2NamesWithoutPartitions) {
  NetworkConfig net;
  net.ros2 = true;
  const std::string run = "r" + std::to_string(getpid());
  expect_a_tool_discovers(net, run,
                          "rt/" + run + "/modem/rx/n3/DepthUpdate aquapath::msg::dds_::DepthUpdate_ partitions=",
                          "rt/" + run + "/modem/tx/DepthUpdate aquapath::msg::dds_::DepthUpdate_ partitions=");
}

// Sets `name` to `value` for one scope.
struct Env {
  Env(const char* name, const char* value) : name_(name) { setenv(name, value, 1); }
  ~Env() { unsetenv(name_); }
  const char* name_;
};

TEST(Network, FromTheEnvironment) {
  {
    Env a("AQUAPATH_INTERFACE", "10.1.0.2"), b("AQUAPATH_PEERS", "10.1.0.1,10.1.0.3"),
        c("AQUAPATH_DISCOVERY_SERVER", "10.1.0.1:11811"), d("AQUAPATH_ROS2", "1");
    const NetworkConfig net = network_from_env();
    EXPECT_EQ(net.interface, "10.1.0.2");
    EXPECT_EQ(net.peers, (std::vector<std::string>{"10.1.0.1", "10.1.0.3"}));
    EXPECT_EQ(net.server_host, "10.1.0.1");
    EXPECT_EQ(net.server_port, 11811);
    EXPECT_TRUE(net.ros2);
  }
  {
    Env a("AQUAPATH_DISCOVERY_SERVER", "20007");  // a port alone: on this host, as before
    EXPECT_EQ(network_from_env().server_host, "127.0.0.1");
    EXPECT_EQ(network_from_env().server_port, 20007);
  }
  const NetworkConfig none = network_from_env();
  EXPECT_TRUE(none.interface.empty() && none.peers.empty() && none.server_port == 0 && !none.ros2);
}

TEST(Network, BadValuesNameTheVariable) {
  auto message = [](const char* name, const char* value) {
    Env e(name, value);
    try {
      network_from_env();
    } catch (const std::invalid_argument& ex) {
      return std::string(ex.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("AQUAPATH_INTERFACE", "eth0").find("AQUAPATH_INTERFACE = 'eth0'"), std::string::npos);
  EXPECT_NE(message("AQUAPATH_PEERS", "10.0.0.1,,").find("AQUAPATH_PEERS"), std::string::npos);
  EXPECT_NE(message("AQUAPATH_PEERS", "10.0.0.1;10.0.0.2").find("not an IPv4 address"), std::string::npos);
  EXPECT_NE(message("AQUAPATH_DISCOVERY_SERVER", "host:11811").find("AQUAPATH_DISCOVERY_SERVER"), std::string::npos);
  EXPECT_NE(message("AQUAPATH_DISCOVERY_SERVER", "10.0.0.1:70000").find("HOST:PORT"), std::string::npos);
  EXPECT_NE(message("AQUAPATH_ROS2", "yes").find("AQUAPATH_ROS2"), std::string::npos);
}

struct RemoveProfile {
  ~RemoveProfile() { std::remove(kProfilePath.c_str()); }
} remove_profile;

}  // namespace
}  // namespace aquapath::dds
