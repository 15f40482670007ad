/// aquapath-probe: a participant that only listens to discovery, as a DDS tool (or ROS 2's
/// `ros2 topic list`) would, and prints what it learned: one line per participant
/// ("participant NAME lease_s=L locators=A,B") and per writer ("writer TOPIC TYPE partitions=P").
/// Its network is the environment's (AQUAPATH_INTERFACE, AQUAPATH_PEERS, ...; dds::network_from_env)
/// and its QoS the XML profile's, like every aquapath process. For the system tests.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include "dds/discovery_probe.h"
#include "dds/participant.h"

int main(int argc, char** argv) {
  int domain = 0;
  double seconds = 10.0;
  std::string until_gone;
  CLI::App app{"aquapath-probe: prints the participants and writers that discovery shows (tests only)"};
  app.add_option("--domain", domain)->required()->check(CLI::Range(0, 232));
  app.add_option("--seconds", seconds, "listen at most this long")->check(CLI::PositiveNumber);
  app.add_option("--until-gone", until_gone, "stop as soon as a participant of this name has left");
  CLI11_PARSE(app, argc, argv);
  aquapath::dds::DiscoveryProbe probe;
  try {
    aquapath::dds::Participant participant(domain, "aquapath-probe", aquapath::dds::network_from_env(), &probe);
    probe.wait(
        [&](const aquapath::dds::DiscoveryProbe::Seen& s) { return !until_gone.empty() && s.gone.count(until_gone); },
        std::chrono::milliseconds(static_cast<long long>(seconds * 1000)));
    participant.close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aquapath-probe: %s\n", e.what());
    return 2;
  }
  const auto seen = probe.seen();
  for (const auto& p : seen.participants) std::printf("participant %s\n", p.c_str());
  for (const auto& w : seen.writers) std::printf("writer %s\n", w.c_str());
  return 0;
}
