// A node process's side of the lock-step (dds/lockstep.h, NodeLink) over real DDS on loopback:
// the emulator's side is played by a second participant in this process that writes steps and
// modem/rx frames by hand. A frame step and its frame are samples of two writers, which may
// arrive in either order: a step whose frame has not come must not hold up the other nodes the
// process hosts (with 20 agents per process, one late frame used to block all 20 and, after 30 s,
// end the process: "the frame of step 2 never arrived on modem/rx").

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <string>
#include <thread>

#include "aquapathPubSubTypes.h"
#include "dds/lockstep.h"
#include "dds/participant.h"
#include "dds/topics.h"

namespace aquapath::dds {
namespace {

using namespace std::chrono_literals;

NetworkConfig loopback() { return NetworkConfig{}; }  // UDPv4 on 127.0.0.1, simple discovery

int test_domain() { return 140 + static_cast<int>(::getpid() % 40); }

aquapath::StepRequest step_sample(core::NodeId node, std::uint32_t step, core::StepKind kind,
                                  const core::Frame* frame = nullptr) {
  aquapath::StepRequest s;
  s.node(node);
  s.run(1);
  s.step(step);
  s.kind(static_cast<std::uint8_t>(kind));
  s.time_s(0.5);
  if (frame) {
    s.frame_type(static_cast<std::uint8_t>(frame->payload.index()));
    s.frame_src(frame->src);
    s.frame_seq(frame->seq);
  }
  return s;
}

/// Waits until `pred` holds or `timeout` passes.
template <typename F>
bool eventually(F pred, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return pred();
}

TEST(NodeLink, AFrameStepWaitingForItsFrameDoesNotHoldUpTheOtherHostedNodes) {
  const std::string run = "nodelink" + std::to_string(::getpid());
  Participant node_side(test_domain(), "test-node", loopback());
  Participant emulator_side(test_domain(), "test-emulator", loopback());
  NodeLink link(node_side, run, {1, 2});
  // The emulator's writers: steps to sensors 1 and 2, frames to sensor 1, and the orders writer
  // (by which the node sees that an emulator is there).
  fdds::DataWriter* to1 = emulator_side.writer<aquapath::StepRequestPubSubType>(topic::kStepRequest, ctl_node(run, 1),
                                                                                kStepHistory, Publish::kSynchronous);
  fdds::DataWriter* to2 = emulator_side.writer<aquapath::StepRequestPubSubType>(topic::kStepRequest, ctl_node(run, 2),
                                                                                kStepHistory, Publish::kSynchronous);
  MediumWriter rx1(emulator_side, modem_rx(run, 1), kStepHistory);
  emulator_side.writer<aquapath::RunOrderPubSubType>(topic::kRunOrder, ctl(run));
  ASSERT_TRUE(eventually(
      [&] {
        fdds::PublicationMatchedStatus a, b;
        to1->get_publication_matched_status(a);
        to2->get_publication_matched_status(b);
        return a.current_count > 0 && b.current_count > 0 && rx1.matched() && link.emulators() > 0;
      },
      20s))
      << "discovery on loopback did not match the test's endpoints";

  core::Frame frame;
  frame.src = core::kRobotId;
  frame.dst = 1;
  frame.seq = 7;
  frame.payload = core::Ack{3};
  const std::map<core::NodeId, std::uint32_t> next{{1, 2}, {2, 2}};
  // Sensor 1's frame step comes first, its frame not yet; then a timer step of sensor 2.
  aquapath::StepRequest s1 = step_sample(1, 2, core::StepKind::kFrame, &frame);
  aquapath::StepRequest s2 = step_sample(2, 2, core::StepKind::kTimer);
  to1->write(&s1);
  to2->write(&s2);
  const auto t0 = std::chrono::steady_clock::now();
  NodeLink::Next got;
  for (int i = 0; i < 20 && !got.step; ++i) got = link.wait(1, next, 250ms);  // up to 5 s
  const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(got.step) << "no step within 5 s: sensor 2's step is held up behind sensor 1's missing frame";
  EXPECT_EQ(got.step->node, 2) << "sensor 1's frame step was taken without its frame";
  EXPECT_LT(waited_s, 5.0);

  // Sensor 1's step is still there, waiting; the late-frame diagnostic names it.
  got = link.wait(1, {{1, 2}}, 300ms);
  EXPECT_FALSE(got.step) << "a frame step was taken before its frame arrived";
  const auto late = link.late_frames(0ms);
  ASSERT_EQ(late.size(), 1u);
  EXPECT_NE(late[0].find("sensor 1's step 2"), std::string::npos) << late[0];
  EXPECT_NE(late[0].find("matched 1 writer"), std::string::npos) << late[0];
  EXPECT_TRUE(link.late_frames(0ms).empty()) << "each late frame is described once";

  // The frame arrives (late): the step is taken with it.
  rx1.write(frame);
  got = {};
  for (int i = 0; i < 20 && !got.step; ++i) got = link.wait(1, {{1, 2}}, 250ms);
  ASSERT_TRUE(got.step) << "sensor 1's step was not taken once its frame arrived";
  EXPECT_EQ(got.step->node, 1);
  EXPECT_EQ(got.step->step, 2u);
  EXPECT_EQ(got.step->kind, core::StepKind::kFrame);
  EXPECT_EQ(got.step->frame.seq, 7);
  EXPECT_EQ(got.step->frame.src, core::kRobotId);
  EXPECT_TRUE(std::holds_alternative<core::Ack>(got.step->frame.payload));
}

TEST(NodeLink, SeesTheEmulatorComeAndGoByItsOrdersWriter) {
  const std::string run = "nodelinkgo" + std::to_string(::getpid());
  Participant node_side(test_domain(), "test-node", loopback());
  NodeLink link(node_side, run, {1});
  EXPECT_EQ(link.emulators(), 0);
  {
    Participant emulator_side(test_domain(), "test-emulator", loopback());
    emulator_side.writer<aquapath::RunOrderPubSubType>(topic::kRunOrder, ctl(run));
    EXPECT_TRUE(eventually([&] { return link.emulators() == 1; }, 20s)) << "the orders writer did not match";
    // Another run's emulator is not this run's.
    emulator_side.writer<aquapath::RunOrderPubSubType>(topic::kRunOrder, ctl(run + "x"));
    std::this_thread::sleep_for(500ms);
    EXPECT_EQ(link.emulators(), 1);
  }  // the emulator's participant leaves: its writer unmatches at once
  EXPECT_TRUE(eventually([&] { return link.emulators() == 0; }, 10s)) << "the emulator's leaving was not seen";
}

}  // namespace
}  // namespace aquapath::dds
