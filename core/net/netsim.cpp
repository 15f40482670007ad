#include "core/net/netsim.h"

#include <cmath>
#include <deque>
#include <map>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/geometry/geometry.h"

namespace aquapath::core {

namespace {

enum class EventKind : std::uint8_t { kTxEnd, kRxEnd, kTimer, kSurface };

struct Event {
  SimTime time_s = 0.0;
  std::uint64_t seq = 0;
  EventKind kind = EventKind::kTxEnd;
  std::size_t node = 0;                ///< index of the node the event happens at
  std::uint64_t key = 0;               ///< timer id or reception id
  std::shared_ptr<const Frame> frame;  ///< surface frames
};

/// Min-heap order: earlier time first, then earlier insertion.
struct Later {
  bool operator()(const Event& a, const Event& b) const {
    if (a.time_s != b.time_s) return a.time_s > b.time_s;
    return a.seq > b.seq;
  }
};

struct Queued {
  Frame frame;
  Phase phase;
};

struct Reception {
  std::size_t receiver = 0;
  std::shared_ptr<const Frame> frame;
  std::string type;
  Phase phase = Phase::kSetup;
  SimTime start_s = 0.0;
  SimTime end_s = 0.0;
  bool intended = false;
  bool collided = false;
  double loss_probability = 0.0;
};

bool overlap(SimTime a0, SimTime a1, SimTime b0, SimTime b1) { return a0 < b1 && b0 < a1; }

}  // namespace

struct NetworkSimulator::Impl {
  class Context : public AgentContext {
   public:
    Context(Impl& sim, std::size_t node) : sim_(sim), node_(node) {}
    SimTime now() const override { return sim_.now_s; }
    void send(const Frame& frame, Phase phase) override { sim_.send(node_, frame, phase); }
    void set_timer(std::uint32_t id, SimTime delay_s) override { sim_.set_timer(node_, id, delay_s); }
    void cancel_timer(std::uint32_t id) override { sim_.nodes[node_].timers.erase(id); }
    void send_surface(const Frame& frame) override { sim_.send_surface(node_, frame); }

   private:
    Impl& sim_;
    std::size_t node_;
  };

  struct Node {
    Agent* agent = nullptr;
    std::unique_ptr<Agent> owned;
    std::unique_ptr<Context> context;
    bool transmitting = false;
    SimTime tx_start_s = 0.0;
    SimTime tx_end_s = 0.0;
    std::deque<Queued> queue;
    std::map<std::uint32_t, std::uint64_t> timers;  ///< id → seq of its live event
    std::vector<std::uint64_t> receiving;           ///< receptions not yet ended
  };

  Impl(AcousticChannel ch, FrameSizer sizer, SimOptions opts)
      : channel(std::move(ch)), payload_bytes(std::move(sizer)), options(opts) {}

  AcousticChannel channel;
  FrameSizer payload_bytes;
  SimOptions options;
  Ledger ledger;
  SimTime now_s = 0.0;
  bool started = false;
  std::vector<Node> nodes;
  std::map<NodeId, std::size_t> index_of;
  std::priority_queue<Event, std::vector<Event>, Later> events;
  std::uint64_t next_seq = 0;
  std::map<std::uint64_t, Reception> receptions;
  std::uint64_t next_reception = 0;
  std::size_t surface_pending = 0;

  Agent& add(Agent* agent, std::unique_ptr<Agent> owned) {
    if (agent == nullptr) throw std::invalid_argument("NetworkSimulator::add_agent: null agent");
    if (started) throw std::logic_error("NetworkSimulator::add_agent: the run has started");
    const NodeId id = agent->id();
    if (index_of.count(id) != 0) {
      throw std::invalid_argument("NetworkSimulator::add_agent: duplicate node id " + std::to_string(id));
    }
    index_of[id] = nodes.size();
    Node n;
    n.agent = agent;
    n.owned = std::move(owned);
    n.context = std::make_unique<Context>(*this, nodes.size());
    nodes.push_back(std::move(n));
    return *agent;
  }

  std::uint64_t push(SimTime time_s, EventKind kind, std::size_t node, std::uint64_t key,
                     std::shared_ptr<const Frame> frame = nullptr) {
    const std::uint64_t seq = next_seq++;
    events.push(Event{time_s, seq, kind, node, key, std::move(frame)});
    return seq;
  }

  void send(std::size_t node, const Frame& frame, Phase phase) {
    Node& n = nodes[node];
    Queued q{frame, phase};
    q.frame.src = n.agent->id();
    if (!n.transmitting && n.queue.empty()) {
      start_transmission(node, std::move(q));
    } else {
      n.queue.push_back(std::move(q));
    }
  }

  void start_transmission(std::size_t node, Queued q) {
    Node& n = nodes[node];
    const std::string type = payload_name(q.frame.payload);
    const std::size_t bytes = payload_bytes(q.frame) + static_cast<std::size_t>(channel.config().frame_overhead_bytes);
    const SimTime airtime_s = channel.airtime_s(bytes);
    n.transmitting = true;
    n.tx_start_s = now_s;
    n.tx_end_s = now_s + airtime_s;
    ledger.record_sent(n.agent->id(), type, q.phase, bytes);

    // Half duplex: what this node is already receiving is lost under its own transmission.
    for (std::uint64_t id : n.receiving) {
      Reception& rx = receptions.at(id);
      if (overlap(rx.start_s, rx.end_s, n.tx_start_s, n.tx_end_s)) rx.collided = true;
    }

    const auto frame = std::make_shared<const Frame>(options.on_air ? options.on_air(q.frame) : std::move(q.frame));
    const Point from = n.agent->position(now_s);
    for (std::size_t j = 0; j < nodes.size(); ++j) {
      if (j == node) continue;
      Node& r = nodes[j];
      const NodeId rid = r.agent->id();
      const double d_m = distance_m(from, r.agent->position(now_s));
      if (!channel.in_range(d_m)) {
        if (frame->dst == rid) ledger.record_reception(rid, type, q.phase, RxOutcome::kLost);
        continue;
      }
      Reception rx;
      rx.receiver = j;
      rx.frame = frame;
      rx.type = type;
      rx.phase = q.phase;
      // The transmission interval shifted by the delay, so that back-to-back frames of one
      // sender stay exactly end to end at every receiver (no rounding overlap).
      const double delay_s = channel.delay_s(d_m);
      rx.start_s = n.tx_start_s + delay_s;
      rx.end_s = n.tx_end_s + delay_s;
      rx.intended = frame->dst == kBroadcast || frame->dst == rid;
      rx.loss_probability = channel.loss_probability(d_m);
      for (std::uint64_t other : r.receiving) {
        Reception& o = receptions.at(other);
        if (overlap(o.start_s, o.end_s, rx.start_s, rx.end_s)) o.collided = rx.collided = true;
      }
      if (r.transmitting && overlap(r.tx_start_s, r.tx_end_s, rx.start_s, rx.end_s)) rx.collided = true;
      const std::uint64_t id = next_reception++;
      const SimTime end_s = rx.end_s;
      receptions.emplace(id, std::move(rx));
      r.receiving.push_back(id);
      push(end_s, EventKind::kRxEnd, j, id);
    }
    push(n.tx_end_s, EventKind::kTxEnd, node, 0);
  }

  void set_timer(std::size_t node, std::uint32_t id, SimTime delay_s) {
    if (!(delay_s >= 0.0) || !std::isfinite(delay_s)) {
      throw std::invalid_argument("set_timer: delay_s = " + std::to_string(delay_s) + ": must be finite and >= 0");
    }
    nodes[node].timers[id] = push(now_s + delay_s, EventKind::kTimer, node, id);
  }

  void send_surface(std::size_t node, const Frame& frame) {
    auto f = std::make_shared<Frame>(frame);
    f->src = nodes[node].agent->id();
    if (f->dst == kBroadcast) {
      for (std::size_t j = 0; j < nodes.size(); ++j) {
        if (j == node) continue;
        push(now_s, EventKind::kSurface, j, 0, f);
        ++surface_pending;
      }
      return;
    }
    const auto it = index_of.find(f->dst);
    if (it == index_of.end()) return;  // nobody at that address
    push(now_s, EventKind::kSurface, it->second, 0, f);
    ++surface_pending;
  }

  /// Handles one event; false when it was a stale (replaced or cancelled) timer.
  bool handle(const Event& ev) {
    Node& n = nodes[ev.node];
    switch (ev.kind) {
      case EventKind::kTxEnd:
        n.transmitting = false;
        if (!n.queue.empty()) {
          Queued next = std::move(n.queue.front());
          n.queue.pop_front();
          start_transmission(ev.node, std::move(next));
        }
        return true;
      case EventKind::kRxEnd: {
        auto it = receptions.find(ev.key);
        Reception rx = std::move(it->second);
        receptions.erase(it);
        for (auto r = n.receiving.begin(); r != n.receiving.end(); ++r) {
          if (*r == ev.key) {
            n.receiving.erase(r);
            break;
          }
        }
        if (!rx.intended) return true;
        const NodeId rid = n.agent->id();
        if (rx.collided) {
          ledger.record_reception(rid, rx.type, rx.phase, RxOutcome::kCollided);
        } else if (channel.lose(rx.loss_probability)) {
          ledger.record_reception(rid, rx.type, rx.phase, RxOutcome::kLost);
        } else {
          ledger.record_reception(rid, rx.type, rx.phase, RxOutcome::kDelivered);
          n.agent->on_frame(*rx.frame, *n.context);
        }
        return true;
      }
      case EventKind::kTimer: {
        const auto it = n.timers.find(static_cast<std::uint32_t>(ev.key));
        if (it == n.timers.end() || it->second != ev.seq) return false;
        n.timers.erase(it);
        n.agent->on_timer(static_cast<std::uint32_t>(ev.key), *n.context);
        return true;
      }
      case EventKind::kSurface:
        --surface_pending;
        n.agent->on_frame(*ev.frame, *n.context);
        return true;
    }
    return true;
  }

  bool agents_done() const {
    for (const Node& n : nodes) {
      if (!n.agent->done()) return false;
    }
    return true;
  }

  bool frames_in_flight() const {
    if (!receptions.empty() || surface_pending != 0) return true;
    for (const Node& n : nodes) {
      if (n.transmitting || !n.queue.empty()) return true;
    }
    return false;
  }

  SimResult run() {
    if (started) throw std::logic_error("NetworkSimulator::run: a simulator runs once");
    started = true;
    now_s = 0.0;
    for (Node& n : nodes) n.agent->on_start(*n.context);
    SimResult result;
    while (true) {
      if (agents_done() && !frames_in_flight()) {
        result.reason = kEndAllDone;
        break;
      }
      if (events.empty()) {
        result.reason = kEndQueueEmpty;
        break;
      }
      if (events.top().time_s > options.max_sim_time_s) {
        now_s = options.max_sim_time_s;
        result.reason = kEndMaxSimTime;
        break;
      }
      const Event ev = events.top();
      events.pop();
      if (options.before_event) options.before_event(ev.time_s);
      now_s = ev.time_s;
      if (handle(ev)) ++result.events_processed;
    }
    result.end_time_s = now_s;
    result.all_done = agents_done();
    return result;
  }
};

NetworkSimulator::NetworkSimulator(AcousticChannel channel, FrameSizer payload_bytes, SimOptions options) {
  if (!payload_bytes) throw std::invalid_argument("NetworkSimulator: the frame sizer is empty");
  if (!(options.max_sim_time_s >= 0.0)) {
    throw std::invalid_argument("NetworkSimulator: max_sim_time_s = " + std::to_string(options.max_sim_time_s) +
                                ": must be >= 0");
  }
  impl_ = std::make_unique<Impl>(std::move(channel), std::move(payload_bytes), options);
}

NetworkSimulator::~NetworkSimulator() = default;
NetworkSimulator::NetworkSimulator(NetworkSimulator&&) noexcept = default;
NetworkSimulator& NetworkSimulator::operator=(NetworkSimulator&&) noexcept = default;

Agent& NetworkSimulator::add_agent(std::unique_ptr<Agent> agent) {
  Agent* raw = agent.get();
  return impl_->add(raw, std::move(agent));
}

Agent& NetworkSimulator::add_agent(Agent* agent) { return impl_->add(agent, nullptr); }

SimResult NetworkSimulator::run() { return impl_->run(); }
SimTime NetworkSimulator::now() const { return impl_->now_s; }
const Ledger& NetworkSimulator::ledger() const { return impl_->ledger; }
const AcousticChannel& NetworkSimulator::channel() const { return impl_->channel; }

}  // namespace aquapath::core
