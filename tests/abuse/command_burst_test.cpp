// A command burst: every frame gets exactly one acknowledgement, in order;
// what the firmware cannot run this cycle is answered BUSY, not dropped.
// (Issue 10, item 2: 1000 STOPs at the same instant got 256 acks.)
#include <gtest/gtest.h>

#include <vector>

#include "aa/hal/channels.hpp"
#include "aa/sil/firmware_host.hpp"
#include "aamsg/command_ack_t.hpp"
#include "aamsg/command_t.hpp"
#include "aamsg/servo_status_t.hpp"

namespace aa::sil {
namespace {

struct Counts {
  std::vector<aamsg::command_ack_t> acks;
  aamsg::servo_status_t last_status{};
};

void run_ticks(FirmwareHost& host, int ticks, Counts& out) {
  for (int i = 0; i < ticks; ++i) {
    for (const auto& frame : host.step()) {
      const int len = static_cast<int>(frame.bytes.size());
      if (frame.channel == static_cast<uint8_t>(hal::Channel::command_ack)) {
        aamsg::command_ack_t ack;
        ASSERT_GT(ack.decode(frame.bytes.data(), 0, len), 0);
        out.acks.push_back(ack);
      } else if (frame.channel == static_cast<uint8_t>(hal::Channel::servo_status)) {
        ASSERT_GT(out.last_status.decode(frame.bytes.data(), 0, len), 0);
      }
    }
  }
}

TEST(CommandBurst, AThousandCommandsAtOnceGetAThousandAcksInOrder) {
  sim::ScenarioConfig scenario;
  scenario.sim.duration_s = 1e6;
  sim::World world(scenario);
  FirmwareHost host(world, firmware_config_for(scenario));
  ASSERT_TRUE(host.ok());
  constexpr int kBurst = 1000;
  for (int seq = 1; seq <= kBurst; ++seq) {
    aamsg::command_t stop{};
    stop.seq = seq;
    stop.kind = aamsg::command_t::KIND_STOP;
    host.send(stop);
  }
  Counts counts;
  run_ticks(host, 1000, counts);  // 1 s: the burst takes 16 command cycles of 64 frames
  ASSERT_EQ(counts.acks.size(), static_cast<std::size_t>(kBurst));
  int accepted = 0;
  int busy = 0;
  for (int i = 0; i < kBurst; ++i) {
    const aamsg::command_ack_t& ack = counts.acks[static_cast<std::size_t>(i)];
    EXPECT_EQ(ack.seq, i + 1);
    EXPECT_EQ(ack.kind, int{aamsg::command_t::KIND_STOP});
    if (ack.result == aamsg::command_ack_t::RESULT_ACCEPTED) {
      ++accepted;
      EXPECT_TRUE(ack.reason.empty());
    } else {
      EXPECT_EQ(ack.result, int{aamsg::command_ack_t::RESULT_BUSY}) << "seq " << ack.seq;
      EXPECT_FALSE(ack.reason.empty());
      ++busy;
    }
  }
  // 16 commands run per 10 ms cycle, 64 frames answered.
  EXPECT_EQ(accepted, kBurst / static_cast<int>(fw::Firmware::kFramesPerRun) * static_cast<int>(fw::Firmware::kCommandsPerRun) +
                          static_cast<int>(fw::Firmware::kCommandsPerRun));
  EXPECT_EQ(accepted + busy, kBurst);
  EXPECT_EQ(host.firmware().commands_busy(), static_cast<uint32_t>(busy));
  EXPECT_EQ(host.firmware().commands_rejected(), 0u);
  EXPECT_EQ(counts.last_status.commands_busy, busy);
  EXPECT_EQ(counts.last_status.commands_lost, 0);
  EXPECT_EQ(host.board().telemetry().dropped(), 0u);
  EXPECT_EQ(host.board().commands().pending_frames(), 0u);
}

// Past the board's receive queue a frame cannot be answered: it is counted
// as lost, and the firmware's telemetry says so.
TEST(CommandBurst, FramesBeyondTheReceiveQueueAreCountedAsLost) {
  sim::ScenarioConfig scenario;
  scenario.sim.duration_s = 1e6;
  sim::World world(scenario);
  FirmwareHost host(world, firmware_config_for(scenario));
  const int capacity = static_cast<int>(hal_sim::SimCommandPort::kDefaultCapacityFrames);
  aamsg::command_t stop{};
  stop.kind = aamsg::command_t::KIND_STOP;
  for (int i = 0; i < capacity + 10; ++i) {
    stop.seq = i;
    host.send(stop);
  }
  Counts counts;
  run_ticks(host, 100, counts);
  EXPECT_EQ(host.board().commands().lost_frames(), 10u);
  EXPECT_EQ(counts.last_status.commands_lost, 10);
}

}  // namespace
}  // namespace aa::sil
