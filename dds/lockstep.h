#pragma once
/// The lock-step virtual clock over DDS. The channel emulator (EmulatorLink) runs the
/// core NetworkSimulator with RemoteAgent proxies; each node process (NodeLink) hosts real agents.
/// Frames travel as IDL samples: a node writes what its modem transmits on <run>/modem/tx, the
/// emulator writes what survives the channel on <run>/modem/rx/<id>. Steps, orders and reports
/// travel on <run>/ctl and <run>/truth. docs/dds.md has the table.

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "aquapath.h"
#include "core/net/remote.h"
#include "core/run/network_runner.h"
#include "dds/participant.h"

namespace aquapath::dds {

/// Sub-run id of a NodeHello that only says "the process is up".
constexpr std::uint32_t kProcessUp = 0xFFFFFFFFu;
/// Sub-run id of a NodeHello that says "the process got the shutdown order and leaves".
constexpr std::uint32_t kProcessDown = 0xFFFFFFFEu;

/// Thrown when the process is asked to stop (SIGINT/SIGTERM) while it waits for a node.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Thrown when another channel emulator of the same run is on the domain.
class RunCollision : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a RunOrder tells the node processes (RunOrder.command, the IDL's ORDER_* constants).
enum class OrderCommand : std::uint8_t { kPrepare = 0, kReport = 1, kShutdown = 2, kRestart = 3, kJoin = 4 };

/// An order with `command` for sub-run `run`; the other fields are left to the caller.
aquapath::RunOrder make_order(OrderCommand command, std::uint32_t run = 0);

/// The command of an order, or nullopt when it is none of OrderCommand's.
std::optional<OrderCommand> command_of(const aquapath::RunOrder& order);

aquapath::MotionSegment to_idl(const core::Motion& m);
core::Motion from_idl(const aquapath::MotionSegment& m);

/// Writers of the medium types (idl/registry.h) on one channel, synchronous (a frame always
/// fits one datagram), created at once so that discovery matches them before the clock starts.
class MediumWriter {
 public:
  /// Each writer keeps the last `depth` frames (participant.h); `matched`, if given, hears their matches.
  MediumWriter(Participant& participant, std::string channel, int depth = kWriterHistory,
               fdds::DataWriterListener* matched = nullptr);
  void write(const core::Frame& frame);
  /// True when every writer has matched at least one reader.
  bool matched() const;

 private:
  std::vector<fdds::DataWriter*> writers_;  ///< by frame type index
};

/// Readers of the medium types (idl/registry.h) on one channel; frames are validated (idl/wire.h).
class MediumReader {
 public:
  /// `only_src`: every frame on this channel must come from that node (a secure run's own tx
  /// channel); others are dropped and counted as rejected.
  MediumReader(Participant& participant, const std::string& channel, Signal* signal,
               std::optional<core::NodeId> only_src = std::nullopt);
  /// The first frame of `type_index` from `src` with `seq`, if it has arrived. Samples that fail
  /// validation are dropped and counted.
  std::optional<core::Frame> try_take(std::size_t type_index, core::NodeId src, std::uint16_t seq);
  long long rejected() const { return rejected_; }
  /// The fewest writers any of its readers (one per frame type) has matched.
  int matched_writers() const;
  /// The writers the reader of frame type `type_index` has matched, and the samples it holds (diagnostics).
  int matched_writers(std::size_t type_index) const;
  std::size_t queued(std::size_t type_index) const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
  std::vector<fdds::DataReader*> readers_;
  std::optional<core::NodeId> only_src_;
  long long rejected_ = 0;
};

/// The emulator's side.
class EmulatorLink {
 public:
  /// `stop` (set by a signal handler) ends every wait with Interrupted.
  EmulatorLink(Participant& participant, const std::string& run, std::chrono::milliseconds step_timeout,
               const std::atomic<bool>* stop = nullptr);
  ~EmulatorLink();  ///< closes the participant first: its readers call this object's inboxes
  /// Refuses to run when another emulator of this run is on the domain: waits `window` for
  /// discovery to show a RunOrder writer of another participant in <run>/ctl (only emulators
  /// write there) and throws RunCollision naming it. Two emulators started together both refuse.
  void claim(std::chrono::milliseconds window);
  /// Creates every endpoint to the nodes in `ids` (their steps and modem/rx frames; in a secure run
  /// their own modem/tx readers), so that discovery matches them with the nodes' endpoints while
  /// their hellos come in.
  void open(const std::vector<core::NodeId>& ids);
  /// Publishes an order to every node process. After the shutdown order, waits (up to 3 s) until
  /// every node process not ended() has said goodbye (a kProcessDown hello) or acknowledged it.
  void order(const aquapath::RunOrder& order);
  /// Node `id`'s process has ended (crashed and killed): no goodbye is waited for from it.
  void ended(core::NodeId id) { ended_.insert(id); }
  /// A `restart` of sensor `id` in sub-run `order.run()` (docs/faults.md): waits up to `timeout`
  /// for a new process of it (a kProcessUp hello from another pid than the crashed one), orders it
  /// to host the restarted agent (`order`: the sub-run's prepare order, made an ORDER_RESTART
  /// here), and waits for its hello of the sub-run; returns the agent's motion. Throws
  /// std::runtime_error naming the sensor when no process comes back in time.
  core::Motion restart(core::NodeId id, aquapath::RunOrder order, std::chrono::milliseconds timeout);
  /// Sensor `id`'s process crashed in an earlier sub-run: waits up to `timeout` for a new process
  /// of it and orders it to prepare sub-run `order.run()` (`order`: its prepare order, made an
  /// ORDER_JOIN here); its hello then comes as the others' (wait_hellos). Throws as restart().
  void rejoin(core::NodeId id, aquapath::RunOrder order, std::chrono::milliseconds timeout);
  /// Waits for the hello of each id for sub-run `run`; returns their initial motions and the
  /// pids; throws std::runtime_error naming the nodes that did not answer in time.
  std::map<core::NodeId, core::Motion> wait_hellos(std::uint32_t run, const std::vector<core::NodeId>& ids,
                                                   std::chrono::milliseconds timeout);
  /// Creates the writers to each node in `ids` (its steps and its modem/rx frames) and waits up to
  /// `timeout` for every one of them, and every reader of the nodes' replies and frames, to have
  /// matched the nodes' processes (those that said hello): the first steps then go straight out
  /// instead of waiting for discovery. Throws std::runtime_error naming what did not match.
  void wait_matched(const std::vector<core::NodeId>& ids, std::chrono::milliseconds timeout);
  /// The transport to node `id` for sub-run `run`.
  core::StepTransport& transport(std::uint32_t run, core::NodeId id);
  /// Asks for the reports of sub-run `run` and collects what arrives in time.
  void collect(std::uint32_t run, const std::vector<core::NodeId>& ids, std::vector<core::SensorReport>& sensors,
               std::optional<core::RobotReport>& robot, std::optional<core::PlannerReport>& planner,
               std::chrono::milliseconds timeout);
  /// Malformed samples refused on modem/tx (and, in a secure run, frames whose src is not their writer).
  long long rejected() const;
  /// Where node `id`'s frames arrive: modem/tx, or in a secure run its own tx channel (whose
  /// reader is created on first use; call early to let discovery match it).
  MediumReader& tx_for(core::NodeId id);
  /// pid of each node process that said hello.
  const std::map<core::NodeId, std::uint32_t>& pids() const { return pids_; }

 private:
  class NodeTransport;
  class ClaimWatch;
  /// Waits for a new process of `id` (a kProcessUp hello from another pid than its last), then
  /// publishes `order` (with `command`, the node and the new pid); returns the new pid.
  std::uint32_t respawned(core::NodeId id, aquapath::RunOrder& order, OrderCommand command,
                          std::chrono::milliseconds timeout);
  /// Throws Interrupted with `what` when a stop was asked for.
  void check_stop(const std::string& what) const;
  /// The writers to node `id` (created on first use).
  MediumWriter& rx_writer(core::NodeId id);
  fdds::DataWriter* step_writer(core::NodeId id);
  Participant& participant_;
  std::string run_;
  std::chrono::milliseconds step_timeout_;
  const std::atomic<bool>* stop_;
  Signal signal_;
  MatchSignal matched_{&signal_};
  Inbox<aquapath::NodeHello> hellos_{&signal_};
  Inbox<aquapath::StepReply> replies_{&signal_};
  fdds::DataReader* replies_reader_ = nullptr;
  Inbox<aquapath::SensorResult> sensor_results_{&signal_};
  Inbox<aquapath::RobotResult> robot_results_{&signal_};
  Inbox<aquapath::PlannerResult> planner_results_{&signal_};
  std::unique_ptr<MediumReader> tx_;
  std::map<core::NodeId, std::unique_ptr<MediumReader>> tx_of_;  ///< secure runs
  fdds::DataWriter* orders_ = nullptr;
  std::map<core::NodeId, fdds::DataWriter*> steps_;
  std::map<core::NodeId, std::unique_ptr<MediumWriter>> rx_;
  std::map<std::pair<std::uint32_t, core::NodeId>, std::unique_ptr<NodeTransport>> transports_;
  std::map<core::NodeId, std::uint32_t> pids_;
  std::set<core::NodeId> ended_;
  std::unique_ptr<ClaimWatch> claim_;
};

/// A node process's side: hosts the agents of the ids it serves.
class NodeLink {
 public:
  /// `stop` (set by a signal handler) ends a wait for a frame with Interrupted.
  NodeLink(Participant& participant, const std::string& run, const std::vector<core::NodeId>& hosted,
           const std::atomic<bool>* stop = nullptr);
  ~NodeLink() { participant_.close(); }  ///< closes the participant first: its readers call our inboxes
  /// The next order, or the next step for one of the hosted nodes in sub-run `run`
  /// (`next_step[id]` is the step each node expects), waiting up to `timeout`. A frame step is
  /// taken only once its frame has arrived on the node's modem/rx channel (the step and the frame
  /// are samples of two writers, which may arrive in either order): until then it waits, while the
  /// other hosted nodes' steps are served.
  struct Next {
    std::optional<aquapath::RunOrder> order;
    std::optional<core::StepRequest> step;
  };
  Next wait(std::uint32_t run, const std::map<core::NodeId, std::uint32_t>& next_step,
            std::chrono::milliseconds timeout);
  void hello(core::NodeId id, std::uint32_t run, const core::Motion& motion);
  /// Transmits the reply's frames on modem/tx, then the reply itself.
  void reply(std::uint32_t run, const core::StepReply& reply);
  void report(std::uint32_t run, const core::SensorReport& r);
  void report(std::uint32_t run, const core::RobotReport& r);
  void report(std::uint32_t run, const core::PlannerReport& r);
  long long rejected() const;
  /// The channel emulators this process sees: the RunOrder writers its orders reader has matched in
  /// <run>/ctl (only an emulator writes there). 0 before discovery found it, and once it has gone
  /// (its participant left, or its lease expired).
  int emulators() const;
  /// Frame steps that have waited longer than `after` for their frame, each described once
  /// (node, step, frame, what its modem/rx reader has matched and holds): for the log.
  std::vector<std::string> late_frames(std::chrono::milliseconds after);
  /// Malformed samples refused on node `id`'s modem/rx channel.
  long long rejected(core::NodeId id) const { return rx_.count(id) ? rx_.at(id)->rejected() : 0; }

 private:
  Participant& participant_;
  std::string run_;
  const std::atomic<bool>* stop_;
  Signal signal_;
  Inbox<aquapath::RunOrder> orders_{&signal_};
  fdds::DataReader* orders_reader_ = nullptr;
  Inbox<aquapath::StepRequest> steps_{&signal_};
  /// Frame steps seen before their frame: (node, step) -> (when first seen, frame type, src, seq, reported).
  struct FrameWait {
    std::chrono::steady_clock::time_point since;
    std::uint8_t type = 0;
    core::NodeId src = 0;
    std::uint16_t seq = 0;
    bool reported = false;
  };
  std::map<std::pair<core::NodeId, std::uint32_t>, FrameWait> frame_waits_;
  std::map<core::NodeId, std::unique_ptr<MediumReader>> rx_;
  std::unique_ptr<MediumWriter> tx_;                             ///< modem/tx (not in a secure run)
  std::map<core::NodeId, std::unique_ptr<MediumWriter>> tx_of_;  ///< secure runs: one channel per hosted node
  fdds::DataWriter* hello_ = nullptr;
  fdds::DataWriter* replies_ = nullptr;
  fdds::DataWriter* replies_async_ = nullptr;  ///< for a reply too large for one datagram (created then)
  fdds::DataWriter* sensor_results_ = nullptr;
  fdds::DataWriter* robot_results_ = nullptr;
  fdds::DataWriter* planner_results_ = nullptr;
  std::uint32_t last_order_ = 0;
  bool have_order_ = false;
};

}  // namespace aquapath::dds
