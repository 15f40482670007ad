#include "dds/participant.h"

#include <arpa/inet.h>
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

void arm_shutdown_watchdog(std::size_t endpoints) {
  const double scaled_s = 10.0 + kShutdownPerEndpoint_s * static_cast<double>(endpoints);
  double bound_s = scaled_s;
  if (const char* text = std::getenv("AQUAPATH_SHUTDOWN_TIMEOUT_S")) {
    try {
      bound_s = std::stod(text);
    } catch (const std::exception&) {
      bound_s = -1.0;
    }
    if (!(bound_s > 0.0 && bound_s < 3600.0)) {
      // Not a usable bound: the default, scaled by the endpoints (a bad value must not shorten it).
      std::fprintf(stderr,
                   "aquapath: AQUAPATH_SHUTDOWN_TIMEOUT_S='%s' is not a number of seconds in (0, 3600); using %g s\n",
                   text, scaled_s);
      bound_s = scaled_s;
    }
  }
  std::thread([bound_s] {
    std::this_thread::sleep_for(std::chrono::duration<double>(bound_s));
    std::fprintf(stderr, "aquapath: DDS shutdown hung for %g s; exiting with code %d\n", bound_s,
                 exit_code::kShutdownHung);
    std::_Exit(exit_code::kShutdownHung);  // a hang is an error, whatever the run's result was
  }).detach();
}

namespace {

/// True for a dotted-quad IPv4 address.
bool is_ipv4(const std::string& text) {
  in_addr a{};
  return inet_pton(AF_INET, text.c_str(), &a) == 1;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    std::size_t end = text.find(sep, begin);
    if (end == std::string::npos) end = text.size();
    out.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  return out;
}

eprosima::fastrtps::rtps::Locator_t udp_locator(const std::string& address, std::uint32_t port = 0) {
  eprosima::fastrtps::rtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, address);
  locator.port = port;
  return locator;
}

}  // namespace

NetworkConfig network_from_env() {
  NetworkConfig net;
  if (const char* v = std::getenv("AQUAPATH_INTERFACE"); v && *v) {
    if (!is_ipv4(v)) throw std::invalid_argument(std::string("AQUAPATH_INTERFACE = '") + v + "': not an IPv4 address");
    net.interface = v;
  }
  if (const char* v = std::getenv("AQUAPATH_PEERS"); v && *v) {
    for (const std::string& peer : split(v, ',')) {
      if (!is_ipv4(peer)) {
        throw std::invalid_argument(std::string("AQUAPATH_PEERS = '") + v + "': '" + peer +
                                    "' is not an IPv4 address (a comma-separated list of them)");
      }
      net.peers.push_back(peer);
    }
  }
  if (const char* v = std::getenv("AQUAPATH_DISCOVERY_SERVER"); v && *v) {
    const std::string text(v);
    const auto colon = text.rfind(':');
    const std::string host = colon == std::string::npos ? "127.0.0.1" : text.substr(0, colon);
    const std::string port = colon == std::string::npos ? text : text.substr(colon + 1);
    const bool digits = !port.empty() && port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos;
    const long p = digits ? std::stol(port) : 0;
    if (!is_ipv4(host) || p < 1 || p > 65535) {
      throw std::invalid_argument("AQUAPATH_DISCOVERY_SERVER = '" + text +
                                  "': must be HOST:PORT (an IPv4 address and a port 1-65535) or a PORT");
    }
    net.server_host = host;
    net.server_port = static_cast<int>(p);
  }
  if (const char* v = std::getenv("AQUAPATH_ROS2"); v && *v) {
    const std::string text(v);
    if (text != "0" && text != "1") throw std::invalid_argument("AQUAPATH_ROS2 = '" + text + "': must be 0 or 1");
    net.ros2 = text == "1";
  }
  return net;
}

Participant::Participant(int domain, const std::string& name) : Participant(domain, name, network_from_env()) {}

// The participant's QoS: the XML default participant profile (Fast DDS reads
// FASTRTPS_DEFAULT_PROFILES_FILE, or DEFAULT_FASTRTPS_PROFILES.xml in the working directory), then:
// - its name (the process);
// - the transport: UDPv4 on one interface, with the profile's socket buffer sizes, unless the
//   profile brings its own transports and AQUAPATH_INTERFACE is not set. Never the built-in shared-memory transport:
//   its segments in /dev/shm outlive a killed process. Default 127.0.0.1: no traffic off the host;
// - discovery: the initial peers (AQUAPATH_PEERS, else the profile's, else the interface), sized
//   to the run (dds/initial_peers.h), or a discovery server's client (AQUAPATH_DISCOVERY_SERVER);
// - DDS Security, in a secure run (add_security).
// Everything else (lease duration, announcement period, ...) is the profile's: docs/dds.md, "QoS".
Participant::Participant(int domain, const std::string& name, const NetworkConfig& net,
                         fdds::DomainParticipantListener* listener)
    : net_(net) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  factory->load_profiles();  // the XML defaults, before they are read (no-op after the first time)
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name(name);
  const std::string interface = net.interface.empty() ? "127.0.0.1" : net.interface;
  const bool profile_transports = !qos.transport().user_transports.empty();
  if (!net.interface.empty() || !profile_transports) {
    qos.transport().use_builtin_transports = false;
    qos.transport().user_transports.clear();
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back(interface);
    // The profile's socket buffer sizes (0: the system's default); Fast DDS 2.9 does not pass them
    // on to a transport the participant brings itself.
    udp->sendBufferSize = qos.transport().send_socket_buffer_size;
    udp->receiveBufferSize = qos.transport().listen_socket_buffer_size;
    configure_initial_peers(qos, *udp, domain);  // the run's participant ids, not 256 (dds/initial_peers.h)
    qos.transport().user_transports.push_back(udp);
  }
  auto& builtin = qos.wire_protocol().builtin;
  if (net.server_port > 0) {
    // A discovery server (fast-discovery-server -i 0 -l HOST -p PORT) instead of every
    // participant announcing itself to every other: for networks of many participants.
    eprosima::fastdds::rtps::RemoteServerAttributes remote;
    remote.ReadguidPrefix("44.53.00.5f.45.50.52.4f.53.49.4d.41");  // the tool's prefix for server id 0
    remote.metatrafficUnicastLocatorList.push_back(
        udp_locator(net.server_host, static_cast<std::uint32_t>(net.server_port)));
    builtin.discovery_config.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
    builtin.discovery_config.m_DiscoveryServers.push_back(remote);
    // A client pings the server every 100 ms (Fast DDS: 450 ms) until the server answers: with
    // the server's own 50 ms period (deploy/run.sh) another emulator of the run is seen in ~0.27 s
    // instead of ~0.95 s (measured at load 12), which is what the claim window waits for.
    builtin.discovery_config.discoveryServer_client_syncperiod = eprosima::fastrtps::Duration_t(0, 100000000u);
  } else if (!net.peers.empty()) {
    builtin.initialPeersList.clear();
    for (const std::string& peer : net.peers) builtin.initialPeersList.push_back(udp_locator(peer));
  } else if (builtin.initialPeersList.empty()) {
    builtin.initialPeersList.push_back(udp_locator(interface));
  }
  add_security(qos);
  participant_ = factory->create_participant(domain, qos, listener);
  if (!participant_) throw std::runtime_error("cannot create the DDS participant on domain " + std::to_string(domain));
}

Participant::~Participant() { close(); }

void Participant::close() {
  if (!participant_) return;
  arm_shutdown_watchdog(endpoints_);
  const auto start = std::chrono::steady_clock::now();
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (took_s > 2.0) std::fprintf(stderr, "aquapath: DDS shutdown of %zu endpoints took %.1f s\n", endpoints_, took_s);
}

// One publisher and one subscriber, the participant's defaults: no partition (the channel, which
// isolates a run and a node, is in the topic name: topics.h, channel_topic).
fdds::Publisher* Participant::publisher() {
  if (publisher_) return publisher_;
  publisher_ = participant_->create_publisher(participant_->get_default_publisher_qos());
  if (!publisher_) throw std::runtime_error("cannot create a publisher");
  return publisher_;
}

fdds::Subscriber* Participant::subscriber() {
  if (subscriber_) return subscriber_;
  subscriber_ = participant_->create_subscriber(participant_->get_default_subscriber_qos());
  if (!subscriber_) throw std::runtime_error("cannot create a subscriber");
  return subscriber_;
}

// Every endpoint: the XML default data_writer / data_reader profile (which the publisher and the
// subscriber hold), then what the lock-step protocol depends on; the profile cannot change these:
// - RELIABLE, unlimited resource limits: a lost or dropped step, order or frame would stall the
//   run or change its result;
// - KEEP_LAST `depth` (participant.h: kWriterHistory, kStepHistory): memory flat over a run; no
//   writer ever has more unacknowledged samples per reader than that (readers KEEP_ALL);
// - TRANSIENT_LOCAL: a reader that matches late (discovery takes its time) still gets every sample;
// - ASYNCHRONOUS publication (unless the writer asks for Publish::kSynchronous: small samples on
//   the lock-step's hot path), DYNAMIC_RESERVE memory: results and orders exceed one datagram and
//   the bounded sequences' maximum sizes are large;
// - no data sharing: its segments in /dev/shm would outlive a killed process.
fdds::DataWriterQos Participant::writer_qos(const fdds::Publisher& publisher, int depth, Publish publish) {
  fdds::DataWriterQos q = publisher.get_default_datawriter_qos();
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  // Results and orders can exceed one UDP datagram: asynchronous mode fragments them. Steps,
  // replies, frames and hellos never do: they go out on the writing thread (one thread hop less).
  q.publish_mode().kind =
      publish == Publish::kSynchronous ? fdds::SYNCHRONOUS_PUBLISH_MODE : fdds::ASYNCHRONOUS_PUBLISH_MODE;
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

fdds::DataReaderQos Participant::reader_qos(const fdds::Subscriber& subscriber) {
  fdds::DataReaderQos q = subscriber.get_default_datareader_qos();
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
