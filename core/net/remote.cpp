#include "core/net/remote.h"

#include <stdexcept>
#include <string>

namespace aquapath::core {

namespace {
/// Records an agent's actions instead of carrying them out.
class RecordingContext : public AgentContext {
 public:
  RecordingContext(SimTime now, std::vector<Action>& out) : now_(now), out_(out) {}
  SimTime now() const override { return now_; }
  void send(const Frame& frame, Phase phase) override {
    Action a;
    a.kind = Action::Kind::kSend;
    a.frame = frame;
    a.phase = phase;
    out_.push_back(a);
  }
  void set_timer(std::uint32_t id, SimTime delay_s) override {
    Action a;
    a.kind = Action::Kind::kSetTimer;
    a.timer_id = id;
    a.delay_s = delay_s;
    out_.push_back(a);
  }
  void cancel_timer(std::uint32_t id) override {
    Action a;
    a.kind = Action::Kind::kCancelTimer;
    a.timer_id = id;
    out_.push_back(a);
  }
  void send_surface(const Frame& frame) override {
    Action a;
    a.kind = Action::Kind::kSurface;
    a.frame = frame;
    out_.push_back(a);
  }

 private:
  SimTime now_;
  std::vector<Action>& out_;
};
}  // namespace

StepReply AgentHost::handle(const StepRequest& request) {
  StepReply reply;
  reply.node = agent_.id();
  reply.step = request.step;
  RecordingContext ctx(request.time_s, reply.actions);
  switch (request.kind) {
    case StepKind::kStart:
      agent_.on_start(ctx);
      break;
    case StepKind::kFrame:
      agent_.on_frame(request.frame, ctx);
      break;
    case StepKind::kTimer:
      agent_.on_timer(request.timer_id, ctx);
      break;
  }
  reply.motion = agent_.motion();
  reply.done = agent_.done();
  return reply;
}

void StepTransport::send(const StepRequest& request) {
  try {
    sent_.push_back(step(request));
  } catch (const NodeGone& e) {
    gone_.emplace_back(request.step, e.what());
  }
}

StepReply StepTransport::receive(std::uint32_t step) {
  for (auto it = gone_.begin(); it != gone_.end(); ++it) {
    if (it->first == step) {
      const std::string why = std::move(it->second);
      gone_.erase(it);
      throw NodeGone(why);
    }
  }
  for (auto it = sent_.begin(); it != sent_.end(); ++it) {
    if (it->step == step) {
      StepReply r = std::move(*it);
      sent_.erase(it);
      return r;
    }
  }
  throw std::logic_error("StepTransport::receive: step " + std::to_string(step) + " was not sent");
}

namespace {
bool same_frame(const Frame& a, const Frame& b) {
  return a.src == b.src && a.dst == b.dst && a.seq == b.seq && a.payload.index() == b.payload.index();
}

StepRequest request_of(const SettledCallback& c, std::uint32_t step) {
  StepRequest r;
  r.node = c.node;
  r.step = step;
  r.time_s = c.time_s;
  switch (c.kind) {
    case SettledCallback::Kind::kStart:
      r.kind = StepKind::kStart;
      break;
    case SettledCallback::Kind::kFrame:
      r.kind = StepKind::kFrame;
      r.frame = c.frame;
      break;
    case SettledCallback::Kind::kTimer:
      r.kind = StepKind::kTimer;
      r.timer_id = c.timer_id;
      break;
  }
  return r;
}
}  // namespace

StepReply StepWindows::step(const StepRequest& req) {
  const auto it = released_.find(req.node);
  if (it != released_.end()) {
    const StepRequest& r = it->second;
    if (r.step != req.step || r.kind != req.kind || r.time_s != req.time_s || r.timer_id != req.timer_id ||
        (req.kind == StepKind::kFrame && !same_frame(r.frame, req.frame))) {
      throw std::logic_error("lookahead: node " + std::to_string(req.node) + " step " + std::to_string(req.step) +
                             " at t = " + std::to_string(req.time_s) + " s is not the step released");
    }
    released_.erase(it);
    return transport_(req.node).receive(req.step);
  }
  // A new window: this step, then every settled callback, all sent before any reply is awaited.
  ++windows_;
  last_step_[req.node] = req.step;
  StepTransport& own = transport_(req.node);
  own.send(req);
  ++steps_;
  for (const SettledCallback& c : sim_.settle()) {
    const StepRequest r = request_of(c, ++last_step_[c.node]);
    transport_(c.node).send(r);
    ++steps_;
    released_.emplace(c.node, r);
  }
  return own.receive(req.step);
}

void RemoteAgent::step(StepKind kind, std::uint32_t timer_id, const Frame* frame, AgentContext& ctx) {
  StepRequest req;
  req.node = id_;
  req.step = ++step_;
  req.kind = kind;
  req.time_s = ctx.now();
  req.timer_id = timer_id;
  if (frame) req.frame = *frame;
  const StepReply reply = windows_ ? windows_->step(req) : transport_.step(req);
  if (reply.node != id_ || reply.step != req.step) {
    throw std::runtime_error("node " + std::to_string(id_) + " answered step " + std::to_string(reply.step) +
                             " of node " + std::to_string(reply.node) + " instead of step " + std::to_string(req.step));
  }
  // Replay in the agent's order: the simulator sees exactly the calls the agent made.
  for (const Action& a : reply.actions) {
    switch (a.kind) {
      case Action::Kind::kSend:
        ctx.send(a.frame, a.phase);
        break;
      case Action::Kind::kSurface:
        ctx.send_surface(a.frame);
        break;
      case Action::Kind::kSetTimer:
        ctx.set_timer(a.timer_id, a.delay_s);
        break;
      case Action::Kind::kCancelTimer:
        ctx.cancel_timer(a.timer_id);
        break;
    }
  }
  motion_ = reply.motion;
  done_ = reply.done;
}

}  // namespace aquapath::core
