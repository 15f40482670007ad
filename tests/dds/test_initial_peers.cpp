// Quiet discovery (issue 10): a participant announces itself to the run's participant ids, not to
// all 256 of the domain, and refuses a participant count it cannot use.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "dds/initial_peers.h"

namespace aquapath::dds {
namespace {

TEST(InitialPeers, TheRunsParticipantsAndASpareOrAllWhenUnknown) {
  EXPECT_EQ(initial_peers_range(nullptr), 256u);                     // not started by deploy/run.sh: as before
  EXPECT_EQ(initial_peers_range("13"), 13u + kSpareParticipantIds);  // the default run's 13 processes
  EXPECT_EQ(initial_peers_range("1"), 1u + kSpareParticipantIds);
  EXPECT_EQ(initial_peers_range("256"), 256u);  // never beyond the domain's ids
}

// Domains 231 and 232 have fewer participant ids whose ports fit in 65 535 (7400 + 250 d + 11 +
// 2 p): a range of 256 there made Fast DDS refuse the participant ("Calculated port number is too
// high"; Profiles.AnInterfaceReplacesTheProfilesTransport failed on domain 231, 1 run in 12).
TEST(InitialPeers, NoFurtherThanTheDomainsPortsReach) {
  const eprosima::fastrtps::rtps::PortParameters port;  // Fast DDS' defaults
  EXPECT_EQ(participant_ids_with_ports(port, 0), 256u);
  EXPECT_EQ(participant_ids_with_ports(port, 230), 256u);
  EXPECT_EQ(participant_ids_with_ports(port, 231), 188u);
  EXPECT_EQ(participant_ids_with_ports(port, 232), 63u);
  // The last id's user unicast port fits, the next one's would not (Fast DDS' getUnicastPort
  // exits the process past 65 535, so it is computed here).
  for (int domain : {231, 232}) {
    const std::uint32_t ids = participant_ids_with_ports(port, domain);
    const auto user_port = [&](std::uint32_t id) {
      return port.portBase + port.domainIDGain * static_cast<std::uint32_t>(domain) + port.offsetd3 +
             port.participantIDGain * id;
    };
    EXPECT_LE(user_port(ids - 1), 65535u) << domain;
    EXPECT_GT(user_port(ids), 65535u) << domain;
  }
}

TEST(InitialPeers, RefusesACountItCannotUseNamingTheVariable) {
  for (const char* bad : {"", "0", "-3", "257", "12x", "many", " 5"}) {
    try {
      initial_peers_range(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("AQUAPATH_PARTICIPANTS"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace aquapath::dds
