#include "dds/participant.h"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <string>
#include <thread>

#include "dds/exit_codes.h"
#include "dds/initial_peers.h"

namespace aquapath::dds {

bool secure() {
  const char* dir = std::getenv("AQUAPATH_SECURE_DIR");
  return dir && *dir;
}

void add_security(fdds::DomainParticipantQos& qos) {
  const char* dir = std::getenv("AQUAPATH_SECURE_DIR");
  const char* id = std::getenv("AQUAPATH_SECURE_ID");
  if (!dir || !*dir) return;
  if (!id || !*id) throw std::runtime_error("AQUAPATH_SECURE_DIR is set but AQUAPATH_SECURE_ID (the identity) is not");
  const std::string d = std::string("file://") + dir + "/";
  auto& p = qos.properties().properties();
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", d + "ca.pem");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", d + id + ".pem");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", d + id + ".key");
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", d + "ca.pem");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", d + "governance.p7s");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", d + "permissions.p7s");
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

void arm_shutdown_watchdog() {
  double bound_s = 10.0;
  if (const char* text = std::getenv("AQUAPATH_SHUTDOWN_TIMEOUT_S")) {
    try {
      bound_s = std::stod(text);
    } catch (const std::exception&) {
      std::fprintf(stderr, "aquapath: AQUAPATH_SHUTDOWN_TIMEOUT_S='%s' is not a number; using 10 s\n", text);
    }
    if (!(bound_s > 0.0 && bound_s < 3600.0)) bound_s = 10.0;
  }
  std::thread([bound_s] {
    std::this_thread::sleep_for(std::chrono::duration<double>(bound_s));
    std::fprintf(stderr, "aquapath: DDS shutdown hung for %g s; exiting with code %d\n", bound_s,
                 exit_code::kShutdownHung);
    std::_Exit(exit_code::kShutdownHung);  // a hang is an error, whatever the run's result was
  }).detach();
}

Participant::Participant(int domain, const std::string& name) {
  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  qos.name(name);
  qos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  configure_initial_peers(qos, *udp);  // the run's participant ids, not 256 (dds/initial_peers.h)
  qos.transport().user_transports.push_back(udp);
  eprosima::fastrtps::rtps::Locator_t peer;
  peer.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
  qos.wire_protocol().builtin.avoid_builtin_multicast = true;
  if (const char* server = std::getenv("AQUAPATH_DISCOVERY_SERVER")) {
    // A discovery server (fast-discovery-server -i 0 -l 127.0.0.1 -p PORT) instead of every
    // participant announcing itself to every other: for networks of many participants.
    const std::string text(server);
    const auto colon = text.rfind(':');
    const int port = colon == std::string::npos ? 11811 : std::stoi(text.substr(colon + 1));
    eprosima::fastdds::rtps::RemoteServerAttributes remote;
    remote.ReadguidPrefix("44.53.00.5f.45.50.52.4f.53.49.4d.41");  // the tool's prefix for server id 0
    eprosima::fastrtps::rtps::Locator_t locator;
    locator.kind = LOCATOR_KIND_UDPv4;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, 127, 0, 0, 1);
    locator.port = static_cast<std::uint32_t>(port);
    remote.metatrafficUnicastLocatorList.push_back(locator);
    qos.wire_protocol().builtin.discovery_config.discoveryProtocol =
        eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
    qos.wire_protocol().builtin.discovery_config.m_DiscoveryServers.push_back(remote);
  } else {
    qos.wire_protocol().builtin.initialPeersList.push_back(peer);
  }
  add_security(qos);
  participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(domain, qos);
  if (!participant_) throw std::runtime_error("cannot create the DDS participant on domain " + std::to_string(domain));
}

Participant::~Participant() { close(); }

void Participant::close() {
  if (!participant_) return;
  arm_shutdown_watchdog();
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
}

fdds::Publisher* Participant::publisher(const std::string& partition) {
  auto it = publishers_.find(partition);
  if (it != publishers_.end()) return it->second;
  fdds::PublisherQos qos = fdds::PUBLISHER_QOS_DEFAULT;
  qos.partition().push_back(partition.c_str());
  fdds::Publisher* p = participant_->create_publisher(qos);
  if (!p) throw std::runtime_error("cannot create a publisher in " + partition);
  publishers_[partition] = p;
  return p;
}

fdds::Subscriber* Participant::subscriber(const std::string& partition) {
  auto it = subscribers_.find(partition);
  if (it != subscribers_.end()) return it->second;
  fdds::SubscriberQos qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  qos.partition().push_back(partition.c_str());
  fdds::Subscriber* s = participant_->create_subscriber(qos);
  if (!s) throw std::runtime_error("cannot create a subscriber in " + partition);
  subscribers_[partition] = s;
  return s;
}

fdds::DataWriterQos Participant::writer_qos(int depth) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  // Results and orders can exceed one UDP datagram: asynchronous mode fragments them.
  q.publish_mode().kind = fdds::ASYNCHRONOUS_PUBLISH_MODE;
  // Bounded sequences make the largest samples big; allocate what each sample needs.
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
  // No data sharing: its segments in /dev/shm would outlive a killed process.
  q.data_sharing().off();
  // Bounded history (participant.h: kWriterHistory, kStepHistory): memory flat over a run.
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.resource_limits().max_samples = 0;  // 0: unlimited (the depth bounds each instance)
  q.resource_limits().max_instances = 0;
  q.resource_limits().max_samples_per_instance = 0;
  return q;
}

fdds::DataReaderQos Participant::reader_qos() {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
  q.data_sharing().off();
  q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.resource_limits().max_samples = 0;
  q.resource_limits().max_instances = 0;
  q.resource_limits().max_samples_per_instance = 0;
  return q;
}

}  // namespace aquapath::dds
