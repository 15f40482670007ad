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
