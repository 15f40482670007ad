#include "dds/lockstep.h"

#include <fastdds/rtps/common/InstanceHandle.h>
#include <unistd.h>

#include <algorithm>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <type_traits>
#include <utility>

#include "aquapathPubSubTypes.h"
#include "core/run/roles.h"
#include "dds/topics.h"
#include "idl/registry.h"
#include "idl/wire.h"

namespace aquapath::dds {

namespace {
using Clock = std::chrono::steady_clock;

/// The endpoints an endpoint has matched now (0 if DDS cannot say).
int matched_count(const fdds::DataReader* r) {
  fdds::SubscriptionMatchedStatus status;
  return r->get_subscription_matched_status(status) == ReturnCode_t::RETCODE_OK ? status.current_count : 0;
}
int matched_count(const fdds::DataWriter* w) {
  fdds::PublicationMatchedStatus status;
  return w->get_publication_matched_status(status) == ReturnCode_t::RETCODE_OK ? status.current_count : 0;
}

// The IDL constants of RunOrder and their C++ names must agree: a mismatch is a build error.
static_assert(static_cast<std::uint8_t>(OrderCommand::kPrepare) == aquapath::ORDER_PREPARE);
static_assert(static_cast<std::uint8_t>(OrderCommand::kReport) == aquapath::ORDER_REPORT);
static_assert(static_cast<std::uint8_t>(OrderCommand::kShutdown) == aquapath::ORDER_SHUTDOWN);
static_assert(static_cast<std::uint8_t>(OrderCommand::kRestart) == aquapath::ORDER_RESTART);
static_assert(static_cast<std::uint8_t>(OrderCommand::kJoin) == aquapath::ORDER_JOIN);
static_assert(static_cast<std::uint8_t>(core::Algorithm::kDepth) == aquapath::ALGORITHM_DEPTH);
static_assert(static_cast<std::uint8_t>(core::Algorithm::kAdaptive) == aquapath::ALGORITHM_ADAPTIVE);
static_assert(static_cast<std::uint8_t>(core::Algorithm::kVoronoi) == aquapath::ALGORITHM_VORONOI);
static_assert(static_cast<std::uint8_t>(core::Algorithm::kTanBug) == aquapath::ALGORITHM_TANBUG);

/// Waits on `signal` until `poll` yields a value, `timeout` passes or `stop` is set (then it
/// returns nothing; the caller tells why). A signal handler cannot notify `signal`, so the wait
/// wakes at least every 200 ms to look at `stop`.
template <typename F>
auto wait_for(Signal& signal, std::chrono::milliseconds timeout, const std::atomic<bool>* stop, F poll)
    -> decltype(poll()) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const std::uint64_t seen = signal.count();
    if (auto v = poll()) return v;
    const auto now = Clock::now();
    if (now >= deadline || (stop && *stop)) return decltype(poll()){};
    signal.wait(seen, std::min(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now),
                               std::chrono::milliseconds(200)));
  }
}

std::string node_name(core::NodeId id) {
  if (id == core::kRobotId) return "the robot";
  if (id == core::kPlannerId) return "the planner";
  return "sensor " + std::to_string(id);
}
}  // namespace

aquapath::MotionSegment to_idl(const core::Motion& m) {
  aquapath::MotionSegment s;
  s.t0(m.t0);
  s.x0(m.p0.x_m);
  s.z0(m.p0.z_m);
  s.t1(m.t1);
  s.x1(m.p1.x_m);
  s.z1(m.p1.z_m);
  return s;
}

core::Motion from_idl(const aquapath::MotionSegment& s) { return {s.t0(), {s.x0(), s.z0()}, s.t1(), {s.x1(), s.z1()}}; }

aquapath::RunOrder make_order(OrderCommand command, std::uint32_t run) {
  aquapath::RunOrder o;
  o.run(run);
  o.command(static_cast<std::uint8_t>(command));
  o.x_quantum_m(core::kDefaultXQuantum_m);  // the emulator sets the run's in a prepare order
  return o;
}

std::optional<OrderCommand> command_of(const aquapath::RunOrder& order) {
  for (OrderCommand c : {OrderCommand::kPrepare, OrderCommand::kReport, OrderCommand::kShutdown, OrderCommand::kRestart,
                         OrderCommand::kJoin}) {
    if (order.command() == static_cast<std::uint8_t>(c)) return c;
  }
  return std::nullopt;
}

MediumWriter::MediumWriter(Participant& participant, std::string channel, int depth,
                           fdds::DataWriterListener* matched) {
  wire::for_each_frame_type([&](const auto& b) {
    writers_.push_back(participant.writer<typename std::decay_t<decltype(b)>::PubSubType>(
        b.topic, channel, depth, Publish::kSynchronous, matched));
  });
}

void MediumWriter::write(const core::Frame& frame) {
  const wire::Sample sample = wire::to_idl(frame);
  fdds::DataWriter* w = writers_.at(sample.index());
  std::visit([&](const auto& s) { w->write(const_cast<void*>(static_cast<const void*>(&s))); }, sample);
}

bool MediumWriter::matched() const {
  return std::all_of(writers_.begin(), writers_.end(), [](const fdds::DataWriter* w) { return matched_count(w) > 0; });
}

struct MediumReader::Impl {
  explicit Impl(Signal* s) : Impl(s, std::make_index_sequence<wire::kTypeCount>{}) {}
  template <std::size_t... I>
  Impl(Signal* s, std::index_sequence<I...>) : inboxes(((void)I, s)...) {}
  /// One inbox per frame type.
  wire::PerFrameType<Inbox> inboxes;
  template <class Idl>
  Inbox<Idl>& inbox() {
    return std::get<Inbox<Idl>>(inboxes);
  }
};

MediumReader::MediumReader(Participant& participant, const std::string& channel, Signal* signal,
                           std::optional<core::NodeId> only_src)
    : impl_(std::make_shared<Impl>(signal)), only_src_(only_src) {
  wire::for_each_frame_type([&](const auto& b) {
    using B = std::decay_t<decltype(b)>;
    readers_.push_back(
        participant.reader<typename B::PubSubType>(b.topic, channel, impl_->inbox<typename B::IdlType>()));
  });
}

int MediumReader::matched_writers() const {
  int fewest = -1;
  for (const fdds::DataReader* r : readers_)
    fewest = fewest < 0 ? matched_count(r) : std::min(fewest, matched_count(r));
  return std::max(fewest, 0);
}

int MediumReader::matched_writers(std::size_t type_index) const {
  return type_index < readers_.size() ? matched_count(readers_[type_index]) : 0;
}

std::size_t MediumReader::queued(std::size_t type_index) const {
  std::size_t n = 0;
  wire::with_frame_type(type_index,
                        [&](const auto& b) { n = impl_->inbox<typename std::decay_t<decltype(b)>::IdlType>().size(); });
  return n;
}

std::optional<core::Frame> MediumReader::try_take(std::size_t type_index, core::NodeId src, std::uint16_t seq) {
  // Malformed samples (a foreign participant on the run's channels) are dropped and counted as
  // they arrive, whatever their src and seq.
  std::apply(
      [&](auto&... inbox) {
        (inbox.drop([&](const auto& x) {
          const bool bad = !wire::from_idl(x) || (only_src_ && x.src() != *only_src_);
          rejected_ += bad ? 1 : 0;
          return bad;
        }),
         ...);
      },
      impl_->inboxes);
  std::optional<core::Frame> out;
  wire::with_frame_type(type_index, [&](const auto& b) {
    auto& inbox = impl_->inbox<typename std::decay_t<decltype(b)>::IdlType>();
    for (;;) {
      auto s = inbox.try_take([&](const auto& x) { return x.src() == src && x.seq() == seq; });
      if (!s) return;
      wire::Decoded d = wire::from_idl(*s);
      if (d) {
        out = std::move(d.frame);
        return;
      }
      ++rejected_;  // malformed: drop it and look for another
    }
  });
  return out;
}

// ---------------------------------------------------------------------------------------------

class EmulatorLink::NodeTransport : public core::StepTransport {
 public:
  NodeTransport(EmulatorLink& link, std::uint32_t run, core::NodeId id) : link_(link), run_(run), id_(id) {}

  core::StepReply step(const core::StepRequest& req) override {
    send(req);
    return receive(req.step);
  }

  /// Writes the request (and the frame it delivers); the node answers while others step too.
  void send(const core::StepRequest& req) override {
    aquapath::StepRequest s;
    s.node(id_);
    s.run(run_);
    s.step(req.step);
    s.kind(static_cast<std::uint8_t>(req.kind));
    s.time_s(req.time_s);
    s.timer_id(req.timer_id);
    if (req.kind == core::StepKind::kFrame) {
      // The frame crosses to the node on its modem/rx channel; the step names it.
      link_.rx_writer(id_).write(req.frame);
      s.frame_type(static_cast<std::uint8_t>(req.frame.payload.index()));
      s.frame_src(req.frame.src);
      s.frame_seq(req.frame.seq);
    }
    link_.step_writer(id_)->write(&s);
    sent_at_[req.step] = req.time_s;
  }

  /// The node's step did not complete (no reply, or a frame it reported never came): a sensor is a
  /// fault the network survives (NodeGone: crashed at this step's time, nothing of the step
  /// applied); the robot or the planner ends the run.
  [[noreturn]] void gone(const std::string& what) const {
    if (core::role_of(id_) == core::Role::kSensor) throw core::NodeGone(what);
    throw std::runtime_error(what);
  }

  /// Waits (up to the step timeout) for the reply to step `step` and the frames it transmitted.
  core::StepReply receive(std::uint32_t step) override {
    const auto sent = sent_at_.find(step);
    if (sent == sent_at_.end())
      throw std::logic_error(node_name(id_) + ": step " + std::to_string(step) + " was not sent");
    const double time_s = sent->second;
    sent_at_.erase(sent);
    auto reply = wait_for(link_.signal_, link_.step_timeout_, link_.stop_, [&] {
      return link_.replies_.try_take(
          [&](const aquapath::StepReply& r) { return r.node() == id_ && r.run() == run_ && r.step() == step; });
    });
    if (!reply) {
      link_.check_stop("interrupted while " + node_name(id_) + " took step " + std::to_string(step) +
                       " at simulated time " + std::to_string(time_s) + " s");
      gone(node_name(id_) + " did not answer step " + std::to_string(step) + " at simulated time " +
           std::to_string(time_s) + " s (its process stopped?)");
    }
    core::StepReply out;
    out.node = id_;
    out.step = step;
    out.motion = from_idl(reply->motion());
    out.done = reply->done();
    for (const aquapath::StepAction& a : reply->actions()) {
      core::Action act;
      act.kind = static_cast<core::Action::Kind>(a.kind());
      act.phase = static_cast<core::Phase>(a.phase());
      act.timer_id = a.timer_id();
      act.delay_s = a.delay_s();
      if (act.kind == core::Action::Kind::kSend) {
        // What the node's modem transmitted, as it went out on modem/tx.
        auto frame = wait_for(link_.signal_, link_.step_timeout_, link_.stop_,
                              [&] { return link_.tx_for(id_).try_take(a.frame_type(), id_, a.frame_seq()); });
        link_.check_stop("interrupted while " + node_name(id_) + "'s frame crossed modem/tx");
        if (!frame)
          gone(node_name(id_) + "'s frame " + std::to_string(a.frame_seq()) + " of step " + std::to_string(step) +
               " at simulated time " + std::to_string(time_s) + " s never reached modem/tx (its process stopped?)");
        act.frame = *frame;
      } else if (act.kind == core::Action::Kind::kSurface) {
        wire::Decoded d = wire::deserialize(a.frame_type(), a.surface());
        if (!d) throw std::runtime_error(node_name(id_) + " sent a malformed surface frame: " + d.error);
        act.frame = *d.frame;
      } else if (act.kind != core::Action::Kind::kSetTimer && act.kind != core::Action::Kind::kCancelTimer) {
        throw std::runtime_error(node_name(id_) + " sent an unknown action");
      }
      out.actions.push_back(act);
    }
    return out;
  }

 private:
  EmulatorLink& link_;
  std::uint32_t run_;
  core::NodeId id_;
  std::map<std::uint32_t, double> sent_at_;  ///< steps sent, not yet answered: their simulated times
};

/// Sees the RunOrder writers in <run>/ctl as discovery matches them.
class EmulatorLink::ClaimWatch : public Inbox<aquapath::RunOrder> {
 public:
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& status) override {
    if (status.current_count_change <= 0) return;
    std::lock_guard<std::mutex> lock(mutex_);
    writers_.insert(eprosima::fastrtps::rtps::iHandle2GUID(status.last_publication_handle).guidPrefix);
  }
  /// A matched writer of another participant than `self`, if any.
  std::optional<eprosima::fastrtps::rtps::GuidPrefix_t> foreign(const eprosima::fastrtps::rtps::GuidPrefix_t& self) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& w : writers_) {
      if (w != self) return w;
    }
    return std::nullopt;
  }

 private:
  std::mutex mutex_;
  std::set<eprosima::fastrtps::rtps::GuidPrefix_t> writers_;
};

EmulatorLink::EmulatorLink(Participant& participant, const std::string& run, std::chrono::milliseconds step_timeout,
                           const std::atomic<bool>* stop)
    : participant_(participant), run_(run), step_timeout_(step_timeout), stop_(stop) {
  participant.reader<aquapath::NodeHelloPubSubType>(topic::kNodeHello, ctl(run), hellos_);
  replies_reader_ = participant.reader<aquapath::StepReplyPubSubType>(topic::kStepReply, ctl(run), replies_);
  participant.reader<aquapath::SensorResultPubSubType>(topic::kSensorResult, truth(run), sensor_results_);
  participant.reader<aquapath::RobotResultPubSubType>(topic::kRobotResult, truth(run), robot_results_);
  participant.reader<aquapath::PlannerResultPubSubType>(topic::kPlannerResult, truth(run), planner_results_);
  // A secure run has no shared tx channel (its permissions allow none): tx_for makes one per node.
  if (!secure()) tx_ = std::make_unique<MediumReader>(participant, modem_tx(run), &signal_);
  orders_ = participant.writer<aquapath::RunOrderPubSubType>(topic::kRunOrder, ctl(run));
}

EmulatorLink::~EmulatorLink() { participant_.close(); }

MediumWriter& EmulatorLink::rx_writer(core::NodeId id) {
  auto& rx = rx_[id];
  if (!rx) rx = std::make_unique<MediumWriter>(participant_, modem_rx(run_, id), kStepHistory, &matched_);
  return *rx;
}

fdds::DataWriter* EmulatorLink::step_writer(core::NodeId id) {
  auto& w = steps_[id];
  if (!w) {
    w = participant_.writer<aquapath::StepRequestPubSubType>(topic::kStepRequest, ctl_node(run_, id), kStepHistory,
                                                             Publish::kSynchronous, &matched_);
  }
  return w;
}

void EmulatorLink::open(const std::vector<core::NodeId>& ids) {
  for (core::NodeId id : ids) {
    step_writer(id);
    rx_writer(id);
    tx_for(id);
  }
}

void EmulatorLink::wait_matched(const std::vector<core::NodeId>& ids, std::chrono::milliseconds timeout) {
  open(ids);
  std::set<std::uint32_t> processes;
  for (core::NodeId id : ids) {
    if (pids_.count(id)) processes.insert(pids_.at(id));
  }
  const int wanted = static_cast<int>(processes.size());
  // What has not matched yet, or nothing.
  auto unmatched = [&]() -> std::optional<std::string> {
    for (core::NodeId id : ids) {
      if (matched_count(step_writer(id)) < 1 || !rx_writer(id).matched())
        return node_name(id) + "'s step and modem/rx readers";
      if (secure() && tx_for(id).matched_writers() < 1) return node_name(id) + "'s modem/tx writers";
    }
    if (matched_count(replies_reader_) < wanted) return "the reply writers of " + std::to_string(wanted) + " processes";
    if (tx_ && tx_->matched_writers() < wanted)
      return "the modem/tx writers of " + std::to_string(wanted) + " processes";
    return std::nullopt;
  };
  std::optional<std::string> left = unmatched();
  const auto deadline = Clock::now() + timeout;
  while (left) {
    const std::uint64_t seen = signal_.count();
    left = unmatched();
    if (!left) break;
    check_stop("interrupted while the nodes' endpoints matched");
    const auto now = Clock::now();
    if (now >= deadline) throw std::runtime_error("discovery did not match " + *left + " in time");
    signal_.wait(seen, std::min(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now),
                                std::chrono::milliseconds(200)));
  }
}

MediumReader& EmulatorLink::tx_for(core::NodeId id) {
  if (!secure()) return *tx_;
  auto& r = tx_of_[id];
  if (!r) r = std::make_unique<MediumReader>(participant_, modem_tx_of(run_, id), &signal_, id);
  return *r;
}

long long EmulatorLink::rejected() const {
  long long n = tx_ ? tx_->rejected() : 0;
  for (const auto& [id, r] : tx_of_) n += r->rejected();
  return n;
}

void EmulatorLink::check_stop(const std::string& what) const {
  if (stop_ && *stop_) throw Interrupted(what);
}

void EmulatorLink::claim(std::chrono::milliseconds window) {
  // Our own orders writer (created in the constructor) matches this reader too; any other
  // RunOrder writer in <run>/ctl is another emulator of the same run, running or starting.
  claim_ = std::make_unique<ClaimWatch>();
  participant_.reader<aquapath::RunOrderPubSubType>(topic::kRunOrder, ctl(run_), *claim_);
  const auto self = orders_->guid().guidPrefix;
  const auto deadline = Clock::now() + window;
  while (Clock::now() < deadline) {
    check_stop("interrupted before the run was claimed");
    if (auto other = claim_->foreign(self)) {
      std::ostringstream who;
      who << *other;
      throw RunCollision("another channel emulator of run '" + run_ + "' is on this domain (participant " + who.str() +
                         "): choose another --run or --domain");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void EmulatorLink::order(const aquapath::RunOrder& o) {
  if (!orders_->write(const_cast<aquapath::RunOrder*>(&o))) throw std::runtime_error("cannot publish a run order");
  // The emulator leaves after the shutdown order: give every node the time to act on it (up to
  // 3 s), or a node that missed the sample under load keeps running until run.sh stops it. Each
  // node process says goodbye when it leaves (a reader that leaves at once may never acknowledge).
  if (command_of(o) != OrderCommand::kShutdown || (stop_ && *stop_)) return;  // a signal: the nodes have it too
  std::set<std::uint32_t> waiting;                                            // pids
  for (const auto& [id, pid] : pids_) {
    if (!ended_.count(id)) waiting.insert(pid);
  }
  for (const auto& [id, pid] : pids_) {
    if (ended_.count(id)) waiting.erase(pid);  // a process of several nodes, one of them crashed: killed
  }
  const auto deadline = Clock::now() + std::chrono::seconds(3);
  while (!waiting.empty()) {
    const std::uint64_t seen = signal_.count();
    while (auto h = hellos_.try_take([](const aquapath::NodeHello& x) { return x.run() == kProcessDown; }))
      waiting.erase(h->pid());
    if (waiting.empty()) break;
    if (orders_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 0)) == ReturnCode_t::RETCODE_OK) break;
    const auto now = Clock::now();
    if (now >= deadline) break;
    signal_.wait(seen, std::min(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now),
                                std::chrono::milliseconds(50)));
  }
}

std::map<core::NodeId, core::Motion> EmulatorLink::wait_hellos(std::uint32_t run, const std::vector<core::NodeId>& ids,
                                                               std::chrono::milliseconds timeout) {
  std::map<core::NodeId, core::Motion> out;
  std::set<core::NodeId> missing(ids.begin(), ids.end());
  const auto deadline = Clock::now() + timeout;
  // A hello from a second process for a node that already answered: two runs share this name.
  auto twin = [&](const aquapath::NodeHello& x) {
    return run == kProcessUp && x.run() == run && pids_.count(x.node()) && pids_.at(x.node()) != x.pid();
  };
  while (!missing.empty()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    auto h = wait_for(signal_, std::max(left, std::chrono::milliseconds(0)), stop_, [&] {
      return hellos_.try_take(
          [&](const aquapath::NodeHello& x) { return (x.run() == run && missing.count(x.node())) || twin(x); });
    });
    check_stop("interrupted while waiting for the nodes");
    if (!h) break;
    if (twin(*h)) {
      throw RunCollision("two processes answer as " + node_name(h->node()) + " in run '" + run_ + "' (pids " +
                         std::to_string(pids_.at(h->node())) + " and " + std::to_string(h->pid()) +
                         "): another run with this name is on the domain");
    }
    out[h->node()] = from_idl(h->motion());
    pids_[h->node()] = h->pid();
    missing.erase(h->node());
  }
  if (!missing.empty()) {
    std::string names;
    for (core::NodeId id : missing) names += (names.empty() ? "" : ", ") + node_name(id);
    throw std::runtime_error("no answer from " + names +
                             (run == kProcessUp ? " (process not up)" : " for sub-run " + std::to_string(run)));
  }
  return out;
}

std::uint32_t EmulatorLink::respawned(core::NodeId id, aquapath::RunOrder& o, OrderCommand command,
                                      std::chrono::milliseconds timeout) {
  const auto old = pids_.find(id);
  const std::uint32_t old_pid = old == pids_.end() ? 0 : old->second;
  // The new process says it is up (its hello writer is new: this is not the crashed one's).
  auto up = wait_for(signal_, timeout, stop_, [&] {
    return hellos_.try_take(
        [&](const aquapath::NodeHello& x) { return x.run() == kProcessUp && x.node() == id && x.pid() != old_pid; });
  });
  check_stop("interrupted while " + node_name(id) + "'s process started again");
  if (!up) {
    throw std::runtime_error("no new process of " + node_name(id) + " came up in " +
                             std::to_string(timeout.count() / 1000) + " s (it crashed before)");
  }
  pids_[id] = up->pid();
  ended_.erase(id);
  o.command(static_cast<std::uint8_t>(command));
  o.node(id);
  o.pid(up->pid());
  order(o);
  return up->pid();
}

core::Motion EmulatorLink::restart(core::NodeId id, aquapath::RunOrder o, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  const std::uint32_t pid = respawned(id, o, OrderCommand::kRestart, timeout);
  const auto left = std::max(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()),
                             std::chrono::milliseconds(0));
  auto h = wait_for(signal_, left, stop_, [&] {
    return hellos_.try_take(
        [&](const aquapath::NodeHello& x) { return x.run() == o.run() && x.node() == id && x.pid() == pid; });
  });
  check_stop("interrupted while " + node_name(id) + " restarted");
  if (!h) {
    throw std::runtime_error(node_name(id) + "'s new process (pid " + std::to_string(pid) +
                             ") did not take up its restart in sub-run " + std::to_string(o.run()));
  }
  return from_idl(h->motion());
}

void EmulatorLink::rejoin(core::NodeId id, aquapath::RunOrder o, std::chrono::milliseconds timeout) {
  respawned(id, o, OrderCommand::kJoin, timeout);
}

core::StepTransport& EmulatorLink::transport(std::uint32_t run, core::NodeId id) {
  auto& t = transports_[{run, id}];
  if (!t) t = std::make_unique<NodeTransport>(*this, run, id);
  return *t;
}

void EmulatorLink::collect(std::uint32_t run, const std::vector<core::NodeId>& ids,
                           std::vector<core::SensorReport>& sensors, std::optional<core::RobotReport>& robot,
                           std::optional<core::PlannerReport>& planner, std::chrono::milliseconds timeout) {
  order(make_order(OrderCommand::kReport, run));
  std::set<core::NodeId> missing(ids.begin(), ids.end());
  const auto deadline = Clock::now() + timeout;
  while (!missing.empty() && Clock::now() < deadline) {
    check_stop("interrupted while collecting the reports");
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    const std::uint64_t seen = signal_.count();
    bool got = false;
    if (auto r = sensor_results_.try_take([&](const auto& x) { return x.run() == run && missing.count(x.node()); })) {
      core::SensorReport s;
      s.id = r->node();
      for (const auto& d : r->depths()) s.depths.emplace_back(d.node_index(), d.z_m());
      s.iterations = r->iterations();
      s.converged = r->converged();
      s.converged_at_s = r->converged_at_s();
      s.objectives = r->objectives();
      s.rejected = r->rejected();
      s.failed = r->failed();
      s.unanswered = r->unanswered();
      for (size_t i = 0; i < r->lost_ids().size() && i < r->lost_at_s().size(); ++i) {
        s.found_lost.emplace_back(r->lost_ids()[i], r->lost_at_s()[i]);
      }
      sensors.push_back(s);
      missing.erase(r->node());
      got = true;
    }
    if (auto r = robot_results_.try_take([&](const auto& x) { return x.run() == run && missing.count(x.node()); })) {
      core::RobotReport s;
      for (size_t i = 0; i < r->path_x_m().size() && i < r->path_z_m().size(); ++i)
        s.travelled.push_back({r->path_x_m()[i], r->path_z_m()[i]});
      s.done = r->done();
      s.failed = r->failed();
      s.message = r->message();
      s.dive_s = r->dive_s();
      s.arrived_s = r->arrived_s();
      s.rejected = r->rejected();
      robot = s;
      missing.erase(r->node());
      got = true;
    }
    if (auto r = planner_results_.try_take([&](const auto& x) { return x.run() == run && missing.count(x.node()); })) {
      core::PlannerReport s;
      s.planned = r->planned();
      for (size_t i = 0; i < r->sense_x_m().size() && i < r->sense_z_m().size(); ++i)
        s.sensing_points.push_back({r->sense_x_m()[i], r->sense_z_m()[i]});
      s.message = r->message();
      planner = s;
      missing.erase(r->node());
      got = true;
    }
    if (!got) signal_.wait(seen, std::min(left, std::chrono::milliseconds(200)));
  }
  // Sorted as the in-process run lists them (by sensor id); missing ones are named by the report.
  std::sort(sensors.begin(), sensors.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
}

// ---------------------------------------------------------------------------------------------

NodeLink::NodeLink(Participant& participant, const std::string& run, const std::vector<core::NodeId>& hosted,
                   const std::atomic<bool>* stop)
    : participant_(participant), run_(run), stop_(stop) {
  const int depth = node_writer_depth(hosted.size());
  // A secure run's permissions allow no shared tx channel: each node has its own (below).
  if (!secure()) tx_ = std::make_unique<MediumWriter>(participant, modem_tx(run), depth);
  orders_reader_ = participant.reader<aquapath::RunOrderPubSubType>(topic::kRunOrder, ctl(run), orders_);
  for (core::NodeId id : hosted)
    participant.reader<aquapath::StepRequestPubSubType>(topic::kStepRequest, ctl_node(run, id), steps_);
  for (core::NodeId id : hosted) rx_[id] = std::make_unique<MediumReader>(participant, modem_rx(run, id), &signal_);
  if (secure()) {
    for (core::NodeId id : hosted)
      tx_of_[id] = std::make_unique<MediumWriter>(participant, modem_tx_of(run, id), depth);
  }
  hello_ = participant.writer<aquapath::NodeHelloPubSubType>(topic::kNodeHello, ctl(run), depth, Publish::kSynchronous);
  replies_ =
      participant.writer<aquapath::StepReplyPubSubType>(topic::kStepReply, ctl(run), depth, Publish::kSynchronous);
  // Every process has all three result writers, used or not: DDS tools (tests/interop) see each
  // topic's writers come and go with the run.
  sensor_results_ = participant.writer<aquapath::SensorResultPubSubType>(topic::kSensorResult, truth(run), depth);
  robot_results_ = participant.writer<aquapath::RobotResultPubSubType>(topic::kRobotResult, truth(run), depth);
  planner_results_ = participant.writer<aquapath::PlannerResultPubSubType>(topic::kPlannerResult, truth(run), depth);
}

NodeLink::Next NodeLink::wait(std::uint32_t run, const std::map<core::NodeId, std::uint32_t>& next_step,
                              std::chrono::milliseconds timeout) {
  Next next;
  auto poll = [&]() -> bool {
    if (auto o = orders_.try_take([&](const aquapath::RunOrder&) { return true; })) {
      next.order = *o;
      return true;
    }
    // Steps for nodes this process does not host, or of earlier sub-runs, are not ours.
    steps_.drop([&](const aquapath::StepRequest& r) { return r.run() < run || !rx_.count(r.node()); });
    // The next step of any hosted node that can be taken now: a frame step once its frame has
    // arrived on the node's modem/rx channel (the step and the frame come from two writers, in
    // either order). A frame step still waiting for its frame does not hold up the others.
    std::optional<core::Frame> frame;
    auto s = steps_.try_take([&](const aquapath::StepRequest& r) {
      auto it = next_step.find(r.node());
      if (r.run() != run || it == next_step.end() || r.step() != it->second) return false;
      if (static_cast<core::StepKind>(r.kind()) != core::StepKind::kFrame) return true;
      frame = rx_.at(r.node())->try_take(r.frame_type(), r.frame_src(), r.frame_seq());
      if (!frame) {
        frame_waits_.try_emplace({r.node(), r.step()},
                                 FrameWait{Clock::now(), r.frame_type(), r.frame_src(), r.frame_seq(), false});
      }
      return frame.has_value();
    });
    if (!s) return false;
    core::StepRequest req;
    req.node = s->node();
    req.step = s->step();
    req.kind = static_cast<core::StepKind>(s->kind());
    req.time_s = s->time_s();
    req.timer_id = s->timer_id();
    if (frame) req.frame = *frame;
    frame_waits_.erase({req.node, req.step});
    next.step = req;
    return true;
  };
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const std::uint64_t seen = signal_.count();
    if (poll()) return next;
    const auto now = Clock::now();
    if (now >= deadline || (stop_ && *stop_)) return next;
    signal_.wait(seen, std::min(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now),
                                std::chrono::milliseconds(200)));
  }
}

int NodeLink::emulators() const { return matched_count(orders_reader_); }

std::vector<std::string> NodeLink::late_frames(std::chrono::milliseconds after) {
  std::vector<std::string> out;
  const auto now = Clock::now();
  for (auto& [key, w] : frame_waits_) {
    if (w.reported || now - w.since < after) continue;
    w.reported = true;
    const MediumReader& rx = *rx_.at(key.first);
    out.push_back(node_name(key.first) + "'s step " + std::to_string(key.second) + " has waited " +
                  std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(now - w.since).count()) +
                  " ms for its frame (type " + std::to_string(w.type) + " from " + std::to_string(w.src) + ", seq " +
                  std::to_string(w.seq) + "): its modem/rx reader of that type has matched " +
                  std::to_string(rx.matched_writers(w.type)) + " writer(s) and holds " +
                  std::to_string(rx.queued(w.type)) + " sample(s)");
  }
  return out;
}

void NodeLink::hello(core::NodeId id, std::uint32_t run, const core::Motion& motion) {
  aquapath::NodeHello h;
  h.node(id);
  h.run(run);
  h.pid(static_cast<std::uint32_t>(::getpid()));
  h.motion(to_idl(motion));
  hello_->write(&h);
}

void NodeLink::reply(std::uint32_t run, const core::StepReply& reply) {
  aquapath::StepReply r;
  r.node(reply.node);
  r.run(run);
  r.step(reply.step);
  r.motion(to_idl(reply.motion));
  r.done(reply.done);
  for (const core::Action& a : reply.actions) {
    aquapath::StepAction s;
    s.kind(static_cast<std::uint8_t>(a.kind));
    s.phase(static_cast<std::uint8_t>(a.phase));
    s.timer_id(a.timer_id);
    s.delay_s(a.delay_s);
    if (a.kind == core::Action::Kind::kSend) {
      core::Frame f = a.frame;
      f.src = reply.node;                                         // the modem stamps its own id
      (tx_of_.count(f.src) ? *tx_of_.at(f.src) : *tx_).write(f);  // on the medium, for the emulator and any DDS tool
      s.frame_type(static_cast<std::uint8_t>(f.payload.index()));
      s.frame_seq(f.seq);
    } else if (a.kind == core::Action::Kind::kSurface) {
      core::Frame f = a.frame;
      f.src = reply.node;
      s.frame_type(static_cast<std::uint8_t>(f.payload.index()));
      s.surface(wire::serialize(f));
    }
    r.actions().push_back(s);
  }
  if (!replies_->write(&r)) {
    // Larger than one datagram (a synchronous writer does not fragment): asynchronously, then.
    if (!replies_async_) {
      replies_async_ = participant_.writer<aquapath::StepReplyPubSubType>(topic::kStepReply, ctl(run_),
                                                                          node_writer_depth(rx_.size()));
    }
    if (!replies_async_->write(&r))
      throw std::runtime_error("cannot publish the reply to step " + std::to_string(reply.step));
  }
}

void NodeLink::report(std::uint32_t run, const core::SensorReport& s) {
  aquapath::SensorResult r;
  r.node(s.id);
  r.run(run);
  for (const auto& [k, z] : s.depths) {
    aquapath::NodeDepth d;
    d.node_index(k);
    d.z_m(z);
    r.depths().push_back(d);
  }
  r.iterations(s.iterations);
  r.converged(s.converged);
  r.converged_at_s(s.converged_at_s);
  r.objectives(s.objectives);
  r.rejected(s.rejected);
  r.failed(s.failed);
  r.unanswered(s.unanswered);
  for (const auto& [id, at] : s.found_lost) {  // what the report's "re-linked past" says
    r.lost_ids().push_back(static_cast<std::uint16_t>(id));
    r.lost_at_s().push_back(at);
  }
  sensor_results_->write(&r);
}

void NodeLink::report(std::uint32_t run, const core::RobotReport& s) {
  aquapath::RobotResult r;
  r.node(core::kRobotId);
  r.run(run);
  for (const core::Point& p : s.travelled) {
    r.path_x_m().push_back(p.x_m);
    r.path_z_m().push_back(p.z_m);
  }
  r.done(s.done);
  r.failed(s.failed);
  r.message(s.message);
  r.dive_s(s.dive_s);
  r.arrived_s(s.arrived_s);
  r.rejected(s.rejected);
  robot_results_->write(&r);
}

void NodeLink::report(std::uint32_t run, const core::PlannerReport& s) {
  aquapath::PlannerResult r;
  r.node(core::kPlannerId);
  r.run(run);
  r.planned(s.planned);
  for (const core::Point& p : s.sensing_points) {
    r.sense_x_m().push_back(p.x_m);
    r.sense_z_m().push_back(p.z_m);
  }
  r.message(s.message);
  planner_results_->write(&r);
}

long long NodeLink::rejected() const {
  long long n = 0;
  for (const auto& [id, r] : rx_) n += r->rejected();
  return n;
}

}  // namespace aquapath::dds
