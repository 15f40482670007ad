/// A foreign participant for the system tests: publishes malformed medium samples on a run's
/// channels (modem/rx of a node and modem/tx), as a broken or hostile DDS tool would; or, with
/// --listen, counts the frames it can read on the run's modem/tx for --seconds; or, with
/// --forge SRC and a node's credentials (a secure run), writes well-formed frames claiming to
/// come from SRC on that node's own tx channel, then tries SRC's channel.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <limits>
#include <thread>

#include "aquapathPubSubTypes.h"
#include "dds/lockstep.h"
#include "dds/participant.h"
#include "dds/topics.h"
#include "idl/registry.h"
#include "idl/wire.h"

int main(int argc, char** argv) {
  std::string run;
  int domain = 0, count = 20, node = 2;
  double seconds = 3.0;
  CLI::App app{"aquapath-inject: malformed samples on a run's medium channels (tests only)"};
  app.add_option("--run", run)->required();
  app.add_option("--domain", domain)->required();
  app.add_option("--node", node, "node whose modem/rx channel is targeted");
  app.add_option("--count", count, "samples of each kind");
  app.add_option("--seconds", seconds, "how long to wait for the run's readers before publishing anyway");
  bool listen = false;
  int forge = 0;
  app.add_option("--forge", forge, "write valid frames with this src on --node's own tx channel (secure runs)");
  app.add_flag("--listen", listen, "only read: print how many DepthUpdate frames modem/tx shows in --seconds");
  CLI11_PARSE(app, argc, argv);
  namespace d = aquapath::dds;
  d::Participant participant(domain, "aquapath-inject");
  if (forge > 0) {
    aquapath::core::Frame f;
    f.src = static_cast<aquapath::core::NodeId>(forge);
    f.payload = aquapath::core::DepthUpdate{};
    if (auto why = aquapath::wire::validate(f)) {
      std::fprintf(stderr, "aquapath-inject: the forged frame is malformed: %s\n", why->c_str());
      return 1;
    }
    d::MediumWriter own(participant, d::modem_tx_of(run, static_cast<unsigned>(node)));
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));  // secure discovery
    for (int i = 0; i < count; ++i) {
      f.seq = static_cast<std::uint16_t>(60000 + i);
      own.write(f);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    bool denied = false;
    try {
      d::MediumWriter other(participant, d::modem_tx_of(run, static_cast<unsigned>(forge)));
      other.write(f);
    } catch (const std::exception&) {
      denied = true;  // access control: not this identity's channel
    }
    std::printf("forged %d frames as %d on node %d's channel; %d's channel: %s\n", count, forge, node, forge,
                denied ? "denied" : "allowed");
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));  // reliable delivery
    return 0;
  }
  if (listen) {
    d::Inbox<aquapath::DepthUpdate> inbox;
    participant.reader<aquapath::DepthUpdatePubSubType>(aquapath::wire::binding_of<aquapath::DepthUpdate>().topic,
                                                        d::modem_tx(run), inbox);
    std::size_t n = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      while (inbox.try_take([](const aquapath::DepthUpdate&) { return true; })) ++n;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    participant.close();  // before the inbox its reader calls goes
    std::printf("received %zu\n", n);
    return 0;
  }
  namespace w = aquapath::wire;
  const char* updates = w::binding_of<aquapath::DepthUpdate>().topic;
  const char* handoffs = w::binding_of<aquapath::WaypointHandoff>().topic;
  auto* rx_updates = participant.writer<aquapath::DepthUpdatePubSubType>(updates, d::modem_rx(run, node));
  auto* tx_updates = participant.writer<aquapath::DepthUpdatePubSubType>(updates, d::modem_tx(run));
  auto* rx_handoffs = participant.writer<aquapath::WaypointHandoffPubSubType>(handoffs, d::modem_rx(run, node));
  // Publish once the run's readers have matched: a sample written before discovery is lost when
  // this process ends (TRANSIENT_LOCAL keeps it only while its writer lives), and on a loaded
  // machine discovery can take longer than the whole injection.
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  auto matched = [](eprosima::fastdds::dds::DataWriter* w) {
    eprosima::fastdds::dds::PublicationMatchedStatus status;
    return w->get_publication_matched_status(status) == ReturnCode_t::RETCODE_OK && status.current_count > 0;
  };
  auto all_matched = [&] { return matched(rx_updates) && matched(tx_updates) && matched(rx_handoffs); };
  while (std::chrono::steady_clock::now() < end && !all_matched()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  int sent = 0;
  while (sent < count) {
    aquapath::DepthUpdate bad;
    bad.src(1);
    bad.dst(0xFFFF);
    bad.seq(static_cast<uint16_t>(60000 + sent));
    bad.phase(9);                                                    // no such phase
    bad.objective_partial(std::numeric_limits<float>::quiet_NaN());  // not a number
    rx_updates->write(&bad);
    tx_updates->write(&bad);
    aquapath::WaypointHandoff h;
    h.src(1);
    h.dst(0xFFFE);
    h.seq(static_cast<uint16_t>(60000 + sent));
    h.indices({0, 1, 2});
    h.waypoints().resize(1);  // lengths disagree
    rx_handoffs->write(&h);
    ++sent;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // Let reliable delivery finish before the writers go.
  const eprosima::fastrtps::Duration_t ack_wait(5, 0);
  for (auto* w : {rx_updates, tx_updates, rx_handoffs}) w->wait_for_acknowledgments(ack_wait);
  return 0;
}
