#pragma once
/// How many participant ids on loopback a participant announces itself to (Fast DDS'
/// UDPv4TransportDescriptor::maxInitialPeersRange). Each participant sends its discovery
/// announcements to that many unicast ports, so the run's traffic grows as participants × range:
/// deploy/run.sh tells every process how many participants the run starts (AQUAPATH_PARTICIPANTS)
/// and the range is that count plus a few spare ids (a foreign participant, such as the system
/// test's injector, or a port taken by another run on the same domain). Fast DDS gives the
/// processes of one host and domain consecutive ids from 0 (the next free port), so the run's
/// own participants are all within it. Unset: ids 0..255, as before.

#include <fastdds/rtps/common/PortParameters.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include <cstdint>
#include <cstdlib>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <stdexcept>
#include <string>

namespace aquapath::dds {

/// Ids announced to when AQUAPATH_PARTICIPANTS is not set (the UDP port range of one domain).
constexpr std::uint32_t kAllParticipantIds = 256;
/// Ids beyond the run's own participants that are announced to as well.
constexpr std::uint32_t kSpareParticipantIds = 1;
/// Announcements a participant sends at start-up, and again whenever it discovers another
/// participant (Fast DDS' default is 5, 100 ms apart): on loopback two suffice, and the periodic
/// announcement (every 3 s) repeats a lost one. Used only with AQUAPATH_PARTICIPANTS.
constexpr std::uint32_t kInitialAnnouncements = 2;

/// The range for a participant count given as text (AQUAPATH_PARTICIPANTS), or kAllParticipantIds
/// for nullptr; throws std::invalid_argument naming the variable for anything but 1..256.
inline std::uint32_t initial_peers_range(const char* participants) {
  if (participants == nullptr) return kAllParticipantIds;
  const std::string text(participants);
  const bool digits = !text.empty() && text.size() <= 4 && text.find_first_not_of("0123456789") == std::string::npos;
  const long n = digits ? std::stol(text) : 0;
  if (n < 1 || n > static_cast<long>(kAllParticipantIds)) {
    throw std::invalid_argument("AQUAPATH_PARTICIPANTS = '" + text +
                                "': must be a whole number of participants in [1, " +
                                std::to_string(kAllParticipantIds) + "]");
  }
  const auto range = static_cast<std::uint32_t>(n) + kSpareParticipantIds;
  return range < kAllParticipantIds ? range : kAllParticipantIds;
}

/// How many participant ids of `domain` have unicast ports (metatraffic and user, the larger
/// offset) within 65 535 for the participant's port parameters, at most kAllParticipantIds. With
/// the defaults that is 256 up to domain 230, 188 on domain 231 and 63 on domain 232: Fast DDS
/// refuses a participant whose initial peers range reaches past the last port ("Calculated port
/// number is too high"), and no participant can have those ids anyway.
inline std::uint32_t participant_ids_with_ports(const eprosima::fastrtps::rtps::PortParameters& port, int domain) {
  const long long offset = port.offsetd1 > port.offsetd3 ? port.offsetd1 : port.offsetd3;
  const long long first = static_cast<long long>(port.portBase) +
                          static_cast<long long>(port.domainIDGain) * (domain < 0 ? 0 : domain) + offset;
  if (first > 65535) return 1;  // the domain itself is out of reach; Fast DDS says so
  if (port.participantIDGain == 0) return kAllParticipantIds;
  const long long ids = (65535 - first) / port.participantIDGain + 1;
  return ids < static_cast<long long>(kAllParticipantIds) ? static_cast<std::uint32_t>(ids) : kAllParticipantIds;
}

/// The range for this process, from its environment.
inline std::uint32_t initial_peers_range() { return initial_peers_range(std::getenv("AQUAPATH_PARTICIPANTS")); }

/// Sets the participant's initial peers range on `domain` (no further than the domain's ports
/// reach: participant_ids_with_ports) and, for a run of known size, its initial announcements
/// (see above).
inline void configure_initial_peers(eprosima::fastdds::dds::DomainParticipantQos& qos,
                                    eprosima::fastdds::rtps::UDPv4TransportDescriptor& udp, int domain) {
  const char* participants = std::getenv("AQUAPATH_PARTICIPANTS");
  const std::uint32_t range = initial_peers_range(participants);
  const std::uint32_t reach = participant_ids_with_ports(qos.wire_protocol().port, domain);
  udp.maxInitialPeersRange = range < reach ? range : reach;
  if (participants != nullptr) {
    qos.wire_protocol().builtin.discovery_config.initial_announcements.count = kInitialAnnouncements;
  }
}

}  // namespace aquapath::dds
