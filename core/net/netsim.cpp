#include "core/net/netsim.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "core/geometry/geometry.h"

namespace aquapath::core {

namespace {

enum class EventKind : std::uint8_t { kTxEnd, kRxEnd, kTimer, kSurface, kCrash, kRestart };

struct Event {
  SimTime time_s = 0.0;
  std::uint64_t seq = 0;
  EventKind kind = EventKind::kTxEnd;
  std::size_t node = 0;                ///< index of the node the event happens at
  std::uint64_t key = 0;               ///< timer id or reception id
  std::shared_ptr<const Frame> frame;  ///< surface frames
};

/// The events' order: earlier time first, then earlier insertion (a strict total order; kept in a
/// sorted set rather than a heap so that settle() can walk the events ahead in order).
struct Earlier {
  bool operator()(const Event& a, const Event& b) const {
    if (a.time_s != b.time_s) return a.time_s < b.time_s;
    return a.seq < b.seq;
  }
};

struct Queued {
  Frame frame;
  Phase phase;
};

/// What every reception of one transmission shares (one allocation per frame, released with the
/// last reception: nothing outlives the frame but the ledger's counts).
struct Transmission {
  Frame frame;
  std::string type;  ///< the ledger's message type
  Phase phase = Phase::kSetup;
};

struct Reception {
  std::size_t receiver = 0;
  std::shared_ptr<const Transmission> tx;
  SimTime start_s = 0.0;
  SimTime end_s = 0.0;
  bool intended = false;
  bool collided = false;
  double loss_probability = 0.0;
  bool settled = false;           ///< settle() proved that `collided` can no longer change
  bool receiver_crashed = false;  ///< the receiver crashed during it (lost even if it restarts first)
};

bool overlap(SimTime a0, SimTime a1, SimTime b0, SimTime b1) { return a0 < b1 && b0 < a1; }

/// Nodes bucketed by x at the scale of the range, so that a transmission visits only the nodes
/// that can hear it instead of every node (the linear simulator of issue 10).
///
/// A node sits in every bucket its motion's x extent [min(p0.x, p1.x), max(p0.x, p1.x)] touches,
/// so wherever it is along that motion it is found; agents change motion() only inside their own
/// callbacks, after which the simulator re-buckets them (a sensor moving in z never changes
/// bucket; the robot's leg spans the buckets it crosses). A receiver within range_m of the sender
/// has |dx| ≤ range_m, so it lies in the buckets of [x − range_m, x + range_m]; the lookup pads
/// that interval by 0.1 % so that rounding can never leave a receiver out. The candidates are
/// then checked with the exact distance, as before, and visited in node order: the index changes
/// which nodes are looked at, never which receive nor in which order.
class RangeIndex {
 public:
  /// range_m > 0 and finite; an ideal channel (unlimited range) has no index.
  explicit RangeIndex(double range_m) : width_m_(range_m) {}

  /// Puts node `node` where `motion` can take it (moving it if it was elsewhere).
  void place(std::size_t node, const Motion& motion) {
    if (node >= spans_.size()) spans_.resize(node + 1);
    const double lo_x = std::min(motion.p0.x_m, motion.p1.x_m);
    const double hi_x = std::max(motion.p0.x_m, motion.p1.x_m);
    Span span;
    if (std::isfinite(lo_x) && std::isfinite(hi_x) && std::abs(lo_x) < kMaxAbs_m && std::abs(hi_x) < kMaxAbs_m) {
      span = {bucket(lo_x), bucket(hi_x), true};
      if (span.hi - span.lo > kMaxSpan) span = Span{};  // a long move: cheaper checked by all
    }
    Span& old = spans_[node];
    if (old.placed && old.lo == span.lo && old.hi == span.hi && old.indexed == span.indexed) return;
    if (old.placed) remove(node, old);
    span.placed = true;
    if (span.indexed) {
      for (std::int64_t b = span.lo; b <= span.hi; ++b) buckets_[b].push_back(node);
    } else {
      everywhere_.push_back(node);
    }
    old = span;
  }

  /// The nodes that may be within range of x (a superset of those that are), ascending, unique.
  void near(double x_m, std::vector<std::size_t>& out) const {
    out = everywhere_;
    if (std::isfinite(x_m) && std::abs(x_m) < kMaxAbs_m) {
      const double reach_m = width_m_ * 1.001;
      const std::int64_t lo = bucket(x_m - reach_m);
      const std::int64_t hi = bucket(x_m + reach_m);
      for (std::int64_t b = lo; b <= hi; ++b) {
        const auto it = buckets_.find(b);
        if (it != buckets_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
      }
    } else {
      for (const auto& [b, members] : buckets_) out.insert(out.end(), members.begin(), members.end());
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }

 private:
  /// Beyond this |x| (or not finite) a node is not bucketed but checked by every transmission.
  static constexpr double kMaxAbs_m = 1e15;
  /// A node whose motion crosses more buckets than this is checked by every transmission.
  static constexpr std::int64_t kMaxSpan = 1024;
  struct Span {
    std::int64_t lo = 0;
    std::int64_t hi = -1;
    bool indexed = false;
    bool placed = false;
  };
  std::int64_t bucket(double x_m) const { return static_cast<std::int64_t>(std::floor(x_m / width_m_)); }
  static void erase_from(std::vector<std::size_t>& v, std::size_t node) {
    const auto it = std::find(v.begin(), v.end(), node);
    if (it != v.end()) v.erase(it);
  }
  void remove(std::size_t node, const Span& span) {
    if (!span.indexed) return erase_from(everywhere_, node);
    for (std::int64_t b = span.lo; b <= span.hi; ++b) {
      const auto it = buckets_.find(b);
      erase_from(it->second, node);
      if (it->second.empty()) buckets_.erase(it);
    }
  }

  double width_m_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> buckets_;
  std::vector<std::size_t> everywhere_;
  std::vector<Span> spans_;
};

}  // namespace

struct NetworkSimulator::Impl {
  class Context : public AgentContext {
   public:
    Context(Impl& sim, std::size_t node) : sim_(sim), node_(node) {}
    SimTime now() const override { return sim_.now_s; }
    void send(const Frame& frame, Phase phase) override { sim_.send(node_, frame, phase); }
    void set_timer(std::uint32_t id, SimTime delay_s) override { sim_.set_timer(node_, id, delay_s); }
    void cancel_timer(std::uint32_t id) override { sim_.cancel_timer(node_, id); }
    void send_surface(const Frame& frame) override { sim_.send_surface(node_, frame); }

   private:
    Impl& sim_;
    std::size_t node_;
  };

  /// A timer's live event (its seq and time: enough to find it in `events`).
  struct TimerRef {
    std::uint64_t seq = 0;
    SimTime time_s = 0.0;
  };

  struct Node {
    Agent* agent = nullptr;
    std::unique_ptr<Agent> owned;
    std::unique_ptr<Context> context;
    bool transmitting = false;
    bool done = false;  ///< agent->done() after its last callback (see note_callback)
    SimTime tx_start_s = 0.0;
    SimTime tx_end_s = 0.0;
    std::deque<Queued> queue;
    std::map<std::uint32_t, TimerRef> timers;  ///< id → its live event
    std::vector<std::uint64_t> receiving;      ///< receptions not yet ended
    bool crashed = false;                      ///< a crash fault took effect (until a restart)
    int crash_iteration = 0;                   ///< an at_iteration crash is due at this callback's end
    Point crashed_at;                          ///< where its modem was when it crashed
  };

  Impl(AcousticChannel ch, FrameSizer sizer, SimOptions opts)
      : channel(std::move(ch)), payload_bytes(std::move(sizer)), options(opts) {
    if (!channel.config().ideal) index.emplace(channel.config().range_m);
  }

  AcousticChannel channel;
  FrameSizer payload_bytes;
  SimOptions options;
  Ledger ledger;
  SimTime now_s = 0.0;
  SimTime stale_horizon = 0.0;  ///< the latest time of a timer event forget() removed
  bool started = false;
  std::vector<Node> nodes;
  std::map<NodeId, std::size_t> index_of;
  std::set<Event, Earlier> events;
  std::uint64_t next_seq = 0;
  std::map<std::uint64_t, Reception> receptions;
  std::uint64_t next_reception = 0;
  // The end condition as counters, kept up to date where the state changes, so that no event
  // scans every node (agents_done() and frames_in_flight() are O(1)).
  std::size_t surface_pending = 0;  ///< surface events not yet handled
  std::size_t done_count = 0;       ///< nodes whose Node::done is true
  std::size_t transmitting = 0;     ///< nodes whose modem is on air
  std::size_t queued = 0;           ///< frames waiting for a busy modem, all nodes
  /// Where the nodes are (none for the ideal channel, where every node hears every frame).
  std::optional<RangeIndex> index;
  std::vector<std::size_t> candidates;  ///< scratch of start_transmission, reused
  std::uint64_t fault_rng = 0;          ///< the loss bursts' stream
  SimResult result;

  /// SplitMix64 (the loss bursts' draws; the same on every platform).
  double fault_uniform() {
    std::uint64_t z = (fault_rng += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }

  std::size_t crashed_count = 0;  ///< nodes crashed so far

  /// Some fault is declared or some node crashed (else the run is exactly as without faults).
  bool faulty() const { return crashed_count != 0 || !options.faults.empty(); }

  /// Node i's radio is off at t (crashed, or in a silent window).
  bool radio_off(std::size_t i, SimTime t) const {
    if (nodes[i].crashed) return true;
    if (options.faults.empty()) return false;
    const NodeId id = nodes[i].agent->id();
    for (const NodeFault& f : options.faults) {
      if (f.kind == NodeFault::Kind::kSilent && f.node == id && f.from_s <= t && t < f.to_s) return true;
    }
    return false;
  }

  /// A loss burst takes this reception (draws once per burst whose window holds now).
  bool burst_loss() {
    bool lost = false;
    for (const NodeFault& f : options.faults) {
      if (f.kind != NodeFault::Kind::kLossBurst || !(f.from_s <= now_s && now_s < f.to_s)) continue;
      if (fault_uniform() < f.probability) lost = true;
    }
    return lost;
  }

  /// Node i's frame starts an iteration at which an at_iteration crash of it is due: that entry's
  /// at_iteration, else 0.
  int crash_iteration_of(std::size_t i, const Frame& frame) const {
    const auto* u = std::get_if<DepthUpdate>(&frame.payload);
    if (u == nullptr) return 0;
    const NodeId id = nodes[i].agent->id();
    for (const NodeFault& f : options.faults) {
      if (f.kind == NodeFault::Kind::kCrash && f.at_iteration > 0 && f.node == id && u->iteration >= f.at_iteration)
        return f.at_iteration;
    }
    return 0;
  }

  /// Node i stops for good: radio and agent (a kCrash fault, or its host is gone).
  void crash(std::size_t i) {
    Node& n = nodes[i];
    if (n.crashed) return;
    n.crashed = true;
    ++crashed_count;
    n.timers.clear();
    for (std::uint64_t id : n.receiving) receptions.at(id).receiver_crashed = true;
    queued -= n.queue.size();
    n.queue.clear();
    if (!n.done) {
      n.done = true;
      ++done_count;
    }
    n.crashed_at = n.agent->position(now_s);
    result.crashed.emplace_back(n.agent->id(), now_s);
    result.crashed_iteration.push_back(n.crash_iteration);
    n.crash_iteration = 0;
    if (options.on_crash) options.on_crash(n.agent->id(), now_s);
  }

  /// Node i, crashed, comes back as a fresh agent that starts now (a kRestart fault).
  void restart(std::size_t i) {
    Node& n = nodes[i];
    if (!n.crashed || !options.on_restart) return;
    Agent* fresh = options.on_restart(n.agent->id(), n.crashed_at, now_s);
    if (fresh == nullptr) return;
    if (fresh->id() != n.agent->id()) {
      throw std::logic_error("NetworkSimulator: the restarted agent of node " + std::to_string(n.agent->id()) +
                             " has id " + std::to_string(fresh->id()));
    }
    n.agent = fresh;
    n.owned.reset();
    n.crashed = false;  // crashed_count stays: the run stays faulty()
    n.done = false;
    --done_count;
    result.restarted.emplace_back(n.agent->id(), now_s);
    if (index) index->place(i, n.agent->motion());
    callback(i, [&] { n.agent->on_start(*n.context); });
  }

  /// Runs one callback of node i; a NodeGone from it crashes the node at now.
  template <class F>
  bool callback(std::size_t i, F&& f) {
    current = i;
    try {
      f();
    } catch (const NodeGone&) {
      current = kNone;
      nodes[i].crash_iteration = 0;
      crash(i);
      return false;
    }
    if (nodes[i].crash_iteration > 0) {
      // An at_iteration crash (NodeFault): it sent nothing of that iteration.
      current = kNone;
      crash(i);
      return false;
    }
    note_callback(i);
    return true;
  }

  // Lookahead (LookaheadOptions; only when max_x_speed_mps is given).
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  bool lookahead = false;
  std::vector<double> max_vx;                  ///< per node
  std::vector<char> surface_sender;            ///< per node
  std::vector<Motion> seen;                    ///< per node: its motion after its last callback
  std::vector<char> outstanding;               ///< per node: a released callback not yet made
  std::unordered_set<std::uint64_t> released;  ///< seqs of released events not yet handled
  std::size_t current = kNone;                 ///< the node whose callback runs
  bool starting = false;                       ///< in the on_start calls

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

  /// After any callback of node i (the only place an agent changes its motion and done state):
  /// re-bucket it and update the done counter.
  void note_callback(std::size_t i) {
    Node& n = nodes[i];
    current = kNone;
    if (n.crashed) return;
    if (lookahead) check_motion(i);
    if (index) index->place(i, n.agent->motion());
    const bool done = n.agent->done();
    if (done != n.done) {
      n.done = done;
      if (done) {
        ++done_count;
      } else {
        --done_count;
      }
    }
  }

  /// The lookahead's bound on x motion (LookaheadOptions): continuous in x, no faster than max_vx.
  void check_motion(std::size_t i) {
    const Motion m = nodes[i].agent->motion();
    const double v = max_vx[i];
    if (std::isinf(v)) return;  // unbounded: its distance to anyone is bounded by 0
    const double jump_m = std::abs(m.at(now_s).x_m - seen[i].at(now_s).x_m);
    const double dx_m = std::abs(m.p1.x_m - m.p0.x_m);
    bool ok = false;
    if (v == 0.0) {
      ok = jump_m == 0.0 && dx_m == 0.0;
    } else {
      const double allowed_m = m.t1 > m.t0 ? v * (1.0 + 1e-6) * (m.t1 - m.t0) + 1e-9 : 1e-9;
      ok = jump_m <= 1e-9 && dx_m <= allowed_m;
    }
    if (!ok) {
      throw std::logic_error("lookahead: node " + std::to_string(nodes[i].agent->id()) + " at t = " +
                             std::to_string(now_s) + " s moves in x beyond its bound of " + std::to_string(v) +
                             " m/s (or jumps): its released neighbours' callbacks may no longer be exact");
    }
    seen[i] = m;
  }

  /// A lower bound, for any time in [now_s, e], of the propagation delay between nodes c and b
  /// (their x distance at now_s less what their x speeds can close by e); +inf when out of range.
  double delay_bound_s(std::size_t c, std::size_t b, SimTime e) const {
    const double dx_m = std::abs(nodes[c].agent->position(now_s).x_m - nodes[b].agent->position(now_s).x_m);
    const double vc = max_vx[c];
    const double vb = max_vx[b];
    if (std::isinf(vc) || std::isinf(vb)) return 0.0;  // a node that may be anywhere
    const double slack_m = (vc + vb) * (1.0 + 1e-6) * (e - now_s) + (vc > 0.0 ? 1e-6 : 0.0) + (vb > 0.0 ? 1e-6 : 0.0);
    const double d_m = std::max(0.0, dx_m * (1.0 - 1e-15) - slack_m);
    if (!channel.config().ideal && d_m > channel.config().range_m) return std::numeric_limits<double>::infinity();
    return channel.delay_s(d_m);
  }

  std::vector<SettledCallback> settle() {
    std::vector<SettledCallback> out;
    // Faults (declared, or a node found gone) are enacted one step at a time: a silent window, a
    // loss burst's draws and a crash are not in the bound below.
    if (!lookahead || current == kNone || faulty()) return out;
    if (starting) {
      // on_start depends on nothing but the node itself: every later one is settled.
      for (std::size_t j = current + 1; j < nodes.size(); ++j) {
        if (outstanding[j]) continue;
        outstanding[j] = 1;
        SettledCallback c;
        c.node = nodes[j].agent->id();
        c.kind = SettledCallback::Kind::kStart;
        out.push_back(c);
      }
      return out;
    }
    if (surface_sender[current]) return out;  // its surface frames come at now_s: it closes the window
    const SimTime T = now_s;
    // A frame not yet on air ends its reception no earlier than this.
    const SimTime horizon_s = T + channel.airtime_s(static_cast<std::size_t>(channel.config().frame_overhead_bytes));
    // The nodes that may start a transmission before a given time, with the earliest such time.
    std::vector<std::pair<std::size_t, SimTime>> may_send{{current, T}};
    std::unordered_set<std::size_t> senders{current};
    auto note_sender = [&](std::size_t j, SimTime t) {
      if (senders.insert(j).second) may_send.emplace_back(j, t);
    };
    std::unordered_set<std::size_t> blocked;  // nodes with an earlier callback not released now
    std::optional<AcousticChannel> shadow;    // the loss draws ahead, on a copy of the generator
    bool draws_known = true;
    for (const Event& ev : events) {
      if (ev.time_s > horizon_s || ev.time_s > options.max_sim_time_s) break;
      const std::size_t b = ev.node;
      switch (ev.kind) {
        case EventKind::kTxEnd:
          if (!nodes[b].queue.empty()) note_sender(b, ev.time_s);
          continue;
        case EventKind::kTimer: {
          const auto t = nodes[b].timers.find(static_cast<std::uint32_t>(ev.key));
          if (t == nodes[b].timers.end() || t->second.seq != ev.seq) continue;  // stale: never called
          break;
        }
        case EventKind::kSurface:
          break;
        case EventKind::kCrash:
        case EventKind::kRestart:
          return out;  // faults: settle() returned above (a window never spans a fault)
        case EventKind::kRxEnd: {
          Reception& rx = receptions.at(ev.key);
          if (!rx.intended) continue;
          const double p = rx.loss_probability;
          const bool may_draw = p > 0.0 && p < 1.0;
          if (!rx.settled) {
            rx.settled = true;
            for (const auto& [c, t_c] : may_send) {
              if (c == b ? t_c < ev.time_s : t_c + delay_bound_s(c, b, ev.time_s) < ev.time_s) {
                rx.settled = false;
                break;
              }
            }
          }
          if (!rx.settled || (may_draw && !rx.collided && !draws_known)) {
            if (!rx.settled && may_draw) draws_known = false;
            note_sender(b, ev.time_s);
            blocked.insert(b);
            continue;
          }
          if (rx.collided) continue;
          if (may_draw) {
            if (!shadow) shadow.emplace(channel);
            if (shadow->lose(p)) continue;
          } else if (p >= 1.0) {
            continue;
          }
          break;
        }
      }
      // A callback of node b at ev.time_s.
      note_sender(b, ev.time_s);
      const bool free = !released.count(ev.seq) && !outstanding[b] && b != current && !blocked.count(b) &&
                        !nodes[b].done;  // a done node's callback might never come (the run may end first)
      if (free) {
        SettledCallback c;
        c.node = nodes[b].agent->id();
        c.time_s = ev.time_s;
        if (ev.kind == EventKind::kTimer) {
          c.kind = SettledCallback::Kind::kTimer;
          c.timer_id = static_cast<std::uint32_t>(ev.key);
        } else {
          c.kind = SettledCallback::Kind::kFrame;
          c.frame = ev.kind == EventKind::kSurface ? *ev.frame : receptions.at(ev.key).tx->frame;
        }
        out.push_back(std::move(c));
        released.insert(ev.seq);
        outstanding[b] = 1;
      }
      blocked.insert(b);
      if (surface_sender[b]) break;  // its surface frames would come before anything later
    }
    return out;
  }

  /// The released callback of `ev` (if it was) comes now: it must come as released.
  void take_released(const Event& ev, bool called) {
    if (released.erase(ev.seq) == 0) return;
    outstanding[ev.node] = 0;
    if (!called) {
      throw std::logic_error("lookahead: the released callback of node " + std::to_string(nodes[ev.node].agent->id()) +
                             " at t = " + std::to_string(ev.time_s) + " s did not happen");
    }
  }

  std::uint64_t push(SimTime time_s, EventKind kind, std::size_t node, std::uint64_t key,
                     std::shared_ptr<const Frame> frame = nullptr) {
    const std::uint64_t seq = next_seq++;
    events.insert(Event{time_s, seq, kind, node, key, std::move(frame)});
    return seq;
  }

  void send(std::size_t node, const Frame& frame, Phase phase) {
    Node& n = nodes[node];
    if (radio_off(node, now_s)) return;  // the radio is off: nothing goes on air
    if (n.crash_iteration > 0) return;   // it crashes at the end of this callback
    if (!options.faults.empty()) {
      n.crash_iteration = crash_iteration_of(node, frame);
      if (n.crash_iteration > 0) return;
    }
    Queued q{frame, phase};
    q.frame.src = n.agent->id();
    if (!n.transmitting && n.queue.empty()) {
      start_transmission(node, std::move(q));
    } else {
      n.queue.push_back(std::move(q));
      ++queued;
    }
  }

  /// The nodes that may hear a frame sent from `from` by node `sender`, ascending (the order the
  /// receptions are created in, hence of their events); the sender is not among them.
  const std::vector<std::size_t>& receivers_near(std::size_t sender, const Point& from) {
    if (index) {
      index->near(from.x_m, candidates);
    } else {
      candidates.resize(nodes.size());
      for (std::size_t j = 0; j < nodes.size(); ++j) candidates[j] = j;
    }
    const auto self = std::lower_bound(candidates.begin(), candidates.end(), sender);
    if (self != candidates.end() && *self == sender) candidates.erase(self);
    return candidates;
  }

  void start_transmission(std::size_t node, Queued q) {
    Node& n = nodes[node];
    auto tx = std::make_shared<Transmission>();
    tx->type = payload_name(q.frame.payload);
    tx->phase = q.phase;
    const std::size_t bytes = payload_bytes(q.frame) + static_cast<std::size_t>(channel.config().frame_overhead_bytes);
    const SimTime airtime_s = channel.airtime_s(bytes);
    n.transmitting = true;
    ++transmitting;
    n.tx_start_s = now_s;
    n.tx_end_s = now_s + airtime_s;
    ledger.record_sent(n.agent->id(), tx->type, q.phase, bytes);

    // Half duplex: what this node is already receiving is lost under its own transmission.
    for (std::uint64_t id : n.receiving) {
      Reception& rx = receptions.at(id);
      if (overlap(rx.start_s, rx.end_s, n.tx_start_s, n.tx_end_s)) rx.collided = true;
    }

    // What the receivers get: the frame as the on-air codec carries it (or as sent).
    tx->frame = options.on_air ? options.on_air(q.frame) : std::move(q.frame);
    const std::shared_ptr<const Transmission> shared = tx;
    const Frame& frame = shared->frame;
    const Point from = n.agent->position(now_s);
    // An addressee the index leaves out is out of range: its loss is counted after the loop (the
    // ledger only sums, so the order of its counts does not matter).
    bool dst_visited = frame.dst == kBroadcast;
    for (const std::size_t j : receivers_near(node, from)) {
      Node& r = nodes[j];
      const NodeId rid = r.agent->id();
      if (frame.dst == rid) dst_visited = true;
      const double d_m = distance_m(from, r.agent->position(now_s));
      if (!channel.in_range(d_m) || (faulty() && radio_off(j, now_s))) {
        if (frame.dst == rid) ledger.record_reception(rid, shared->type, q.phase, RxOutcome::kLost);
        continue;
      }
      Reception rx;
      rx.receiver = j;
      rx.tx = shared;
      // The transmission interval shifted by the delay, so that back-to-back frames of one
      // sender stay exactly end to end at every receiver (no rounding overlap).
      const double delay_s = channel.delay_s(d_m);
      rx.start_s = n.tx_start_s + delay_s;
      rx.end_s = n.tx_end_s + delay_s;
      rx.intended = frame.dst == kBroadcast || frame.dst == rid;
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
    if (!dst_visited) {
      const auto it = index_of.find(frame.dst);
      if (it != index_of.end() && it->second != node) {
        ledger.record_reception(frame.dst, shared->type, q.phase, RxOutcome::kLost);
      }
    }
    push(n.tx_end_s, EventKind::kTxEnd, node, 0);
  }

  void set_timer(std::size_t node, std::uint32_t id, SimTime delay_s) {
    if (!(delay_s >= 0.0) || !std::isfinite(delay_s)) {
      throw std::invalid_argument("set_timer: delay_s = " + std::to_string(delay_s) + ": must be finite and >= 0");
    }
    auto& timers = nodes[node].timers;
    const auto old = timers.find(id);
    if (old != timers.end()) forget(old->second);
    const SimTime at = now_s + delay_s;
    timers[id] = TimerRef{push(at, EventKind::kTimer, node, id), at};
  }

  void cancel_timer(std::size_t node, std::uint32_t id) {
    auto& timers = nodes[node].timers;
    const auto it = timers.find(id);
    if (it == timers.end()) return;
    forget(it->second);
    timers.erase(it);
  }

  /// A timer re-set or cancelled: its event would only be popped and skipped, so it leaves the
  /// queue now (a watchdog re-armed on every frame kept one event per re-arming until its time:
  /// scale-200's ADAPTIVE peaked at 195 476 queued events, 220 without them). What popping it did is kept: the clock
  /// ran to its time, which matters only once no live event is left (run(): stale_horizon). A released event stays: its
  /// release is settled when it is popped (take_released).
  void forget(const TimerRef& ref) {
    if (released.count(ref.seq)) return;
    events.erase(Event{ref.time_s, ref.seq, EventKind::kTimer, 0, 0, nullptr});
    stale_horizon = std::max(stale_horizon, ref.time_s);
  }

  void send_surface(std::size_t node, const Frame& frame) {
    auto f = std::make_shared<Frame>(frame);
    f->src = nodes[node].agent->id();
    if (lookahead && !surface_sender[node]) {
      for (std::size_t j = 0; j < nodes.size(); ++j) {
        const bool reaches = f->dst == kBroadcast ? j != node : nodes[j].agent->id() == f->dst;
        if (reaches && outstanding[j]) {
          throw std::logic_error("lookahead: node " + std::to_string(f->src) + " sent a surface frame to node " +
                                 std::to_string(nodes[j].agent->id()) +
                                 " after a later callback of it was released; it must be a surface sender");
        }
      }
    }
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
        --transmitting;
        while (!n.queue.empty()) {
          Queued next = std::move(n.queue.front());
          n.queue.pop_front();
          --queued;
          if (radio_off(ev.node, now_s)) continue;  // silent: dropped before the air
          start_transmission(ev.node, std::move(next));
          break;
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
        const Transmission& tx = *rx.tx;
        if (rx.collided) {
          ledger.record_reception(rid, tx.type, tx.phase, RxOutcome::kCollided);
          take_released(ev, false);
          return true;
        }
        // The channel draws first, whatever the faults: a node found gone at this delivery and
        // the crash entry at its time then leave the channel's stream in the same state.
        const bool channel_lost = channel.lose(rx.loss_probability);
        if (faulty() && (rx.receiver_crashed || radio_off(ev.node, now_s) || burst_loss())) {
          ledger.record_reception(rid, tx.type, tx.phase, RxOutcome::kLost);
          take_released(ev, false);
        } else if (channel_lost) {
          ledger.record_reception(rid, tx.type, tx.phase, RxOutcome::kLost);
          take_released(ev, false);
        } else {
          // A node whose host is gone did not take the frame: it crashed before it (a crash
          // entry at this time loses it the same way).
          take_released(ev, true);
          const bool taken = callback(ev.node, [&] { n.agent->on_frame(tx.frame, *n.context); });
          ledger.record_reception(rid, tx.type, tx.phase, taken ? RxOutcome::kDelivered : RxOutcome::kLost);
        }
        return true;
      }
      case EventKind::kTimer: {
        const auto it = n.timers.find(static_cast<std::uint32_t>(ev.key));
        if (it == n.timers.end() || it->second.seq != ev.seq) {
          take_released(ev, false);
          return false;
        }
        n.timers.erase(it);
        take_released(ev, true);
        callback(ev.node, [&] { n.agent->on_timer(static_cast<std::uint32_t>(ev.key), *n.context); });
        return true;
      }
      case EventKind::kSurface:
        --surface_pending;
        take_released(ev, true);
        if (n.crashed) return true;
        callback(ev.node, [&] { n.agent->on_frame(*ev.frame, *n.context); });
        return true;
      case EventKind::kCrash:
        crash(ev.node);
        return true;
      case EventKind::kRestart:
        restart(ev.node);
        return true;
    }
    return true;
  }

  bool agents_done() const { return done_count == nodes.size(); }

  bool frames_in_flight() const {
    return !receptions.empty() || surface_pending != 0 || transmitting != 0 || queued != 0;
  }

  SimResult run() {
    if (started) throw std::logic_error("NetworkSimulator::run: a simulator runs once");
    started = true;
    now_s = 0.0;
    stale_horizon = 0.0;
    // Every node is placed before the first on_start, which may already transmit.
    if (index) {
      for (std::size_t i = 0; i < nodes.size(); ++i) index->place(i, nodes[i].agent->motion());
    }
    fault_rng = options.fault_seed * 0x2545F4914F6CDD1Dull + 0x6A09E667F3BCC909ull;
    // Crashes are the first events of their time (pushed before any other): a node crashed at t
    // handles nothing at t. A crash at 0 takes the node before its start.
    // Restarts come next, in their entries' order (a restart at 0 finds nothing crashed).
    for (const NodeFault& f : options.faults) {
      if (f.kind != NodeFault::Kind::kCrash || f.at_iteration > 0) continue;
      const auto it = index_of.find(f.node);
      if (it == index_of.end()) continue;
      if (f.from_s <= 0.0) {
        crash(it->second);
      } else {
        push(f.from_s, EventKind::kCrash, it->second, 0);
      }
    }
    for (const NodeFault& f : options.faults) {
      if (f.kind != NodeFault::Kind::kRestart || f.from_s <= 0.0) continue;
      const auto it = index_of.find(f.node);
      if (it != index_of.end()) push(f.from_s, EventKind::kRestart, it->second, 0);
    }
    lookahead = static_cast<bool>(options.lookahead.max_x_speed_mps);
    if (lookahead) {
      for (const Node& n : nodes) {
        const double v = options.lookahead.max_x_speed_mps(n.agent->id());
        if (!(v >= 0.0)) {
          throw std::invalid_argument("lookahead: max_x_speed_mps of node " + std::to_string(n.agent->id()) + " = " +
                                      std::to_string(v) + ": must be >= 0 (or infinite)");
        }
        max_vx.push_back(v);
        const auto& ss = options.lookahead.surface_senders;
        surface_sender.push_back(std::find(ss.begin(), ss.end(), n.agent->id()) != ss.end());
        seen.push_back(n.agent->motion());
      }
      outstanding.assign(nodes.size(), 0);
    }
    starting = true;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (lookahead) outstanding[i] = 0;
      if (nodes[i].crashed) continue;
      callback(i, [&] { nodes[i].agent->on_start(*nodes[i].context); });
    }
    starting = false;
    while (true) {
      if (agents_done() && !frames_in_flight()) {
        result.reason = kEndAllDone;
        break;
      }
      if (events.empty()) {
        // The forgotten timers' events would have been popped last, one by one: the clock
        // runs to the latest of them (or stops at max_sim_time_s), exactly as it did.
        if (stale_horizon > now_s) {
          if (stale_horizon > options.max_sim_time_s) {
            now_s = options.max_sim_time_s;
            result.reason = kEndMaxSimTime;
            break;
          }
          if (options.before_event) options.before_event(stale_horizon);
          now_s = stale_horizon;
        }
        result.reason = kEndQueueEmpty;
        break;
      }
      if (events.begin()->time_s > options.max_sim_time_s) {
        now_s = options.max_sim_time_s;
        result.reason = kEndMaxSimTime;
        break;
      }
      const Event ev = *events.begin();
      events.erase(events.begin());
      if (options.before_event) options.before_event(ev.time_s);
      now_s = ev.time_s;
      if (handle(ev)) ++result.events_processed;
    }
    result.end_time_s = now_s;
    result.all_done = agents_done();
    return std::move(result);
  }
};

bool restarts_after_a_crash(const std::vector<NodeFault>& faults, const NodeFault& restart) {
  double crashed_at = -1.0, restarted_at = -1.0;
  for (const NodeFault& e : faults) {
    if (e.node != restart.node || !(e.from_s < restart.from_s)) continue;
    if (e.kind == NodeFault::Kind::kCrash && e.at_iteration == 0) crashed_at = std::max(crashed_at, e.from_s);
    if (e.kind == NodeFault::Kind::kRestart) restarted_at = std::max(restarted_at, e.from_s);
  }
  return crashed_at >= 0.0 && restarted_at < crashed_at;
}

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
std::vector<SettledCallback> NetworkSimulator::settle() { return impl_->settle(); }
SimTime NetworkSimulator::now() const { return impl_->now_s; }
const Ledger& NetworkSimulator::ledger() const { return impl_->ledger; }
std::size_t NetworkSimulator::queued_events() const { return impl_->events.size(); }
const AcousticChannel& NetworkSimulator::channel() const { return impl_->channel; }

}  // namespace aquapath::core
