// The simulator's HAL implementation: each interface does what its header promises.
#include "aa/hal_sim/sim_board.hpp"

#include <gtest/gtest.h>

#include <array>
#include <chrono>

namespace aa::hal_sim {
namespace {

sim::ScenarioConfig config_with_step(double step_s) {
  auto config = sim::parse_scenario("", "test");
  config.sim.step_s = step_s;
  return config;
}

void busy_wait_us(int us) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(us);
  while (std::chrono::steady_clock::now() < until) {
  }
}

TEST(SimBoard, ClockCountsMillisecondsAndWrapsModulo2To32) {
  sim::World world(config_with_step(0.0005));
  SimBoard sim_board(world, 0xFFFFFFFEu);
  hal::Board board = sim_board.board();
  EXPECT_EQ(board.clock.tick_hz(), 1000u);
  EXPECT_EQ(board.clock.ticks(), 0xFFFFFFFEu);
  for (int i = 0; i < 6; ++i) world.step();  // 3 ms
  EXPECT_EQ(board.clock.ticks(), 1u);
  EXPECT_EQ(board.clock.ticks() - 0xFFFFFFFEu, 3u);  // unsigned differences survive the wrap
}

TEST(SimBoard, CycleCounterStartsAtItsValueAndWrapsModulo2To32) {
  sim::World world(config_with_step(0.001));
  constexpr uint32_t kStart = 0xFFFFFFFFu - 999;  // 1 us of host time before the wrap
  SimBoard sim_board(world, 0, kStart);
  hal::Board board = sim_board.board();
  busy_wait_us(20);
  const uint32_t now = board.cycles.cycles();
  EXPECT_LT(now, kStart);  // wrapped
  const uint32_t elapsed_us = (now - kStart) / board.cycles.cycles_per_us();
  EXPECT_GE(elapsed_us, 20u);
  EXPECT_LT(elapsed_us, 1'000'000u);
}

// Paused, the counter stands still but for the injected work per read;
// resumed, it counts host time again.
TEST(SimBoard, PausedCycleCounterCountsOnlyTheInjectedWork) {
  SimCycleCounter counter(0);
  counter.set_host_timed(false);
  const uint32_t paused = counter.cycles();
  busy_wait_us(50);
  EXPECT_EQ(counter.cycles(), paused);
  counter.set_extra_us_per_read(7);
  EXPECT_EQ(counter.cycles() - paused, 7000u);
  EXPECT_EQ(counter.cycles() - paused, 14000u);
  counter.set_extra_us_per_read(0);
  counter.set_host_timed(true);
  const uint32_t resumed = counter.cycles();
  busy_wait_us(20);
  EXPECT_GE(counter.cycles() - resumed, 20'000u);
}

TEST(SimBoard, MotorDriverRejectsBadDutyAndCoasts) {
  sim::World world(config_with_step(0.001));
  SimBoard sim_board(world);
  hal::Board board = sim_board.board();
  EXPECT_EQ(board.motor.set_output(hal::DriveMode::forward, hal::kDutyFullQ15), hal::Status::ok);
  for (int i = 0; i < 200; ++i) world.step();
  EXPECT_GT(world.truth().q_deg[0], 0.2);  // 0.2 s into a 2.1 s time constant
  EXPECT_EQ(board.motor.set_output(hal::DriveMode::forward, hal::kDutyFullQ15 + 1), hal::Status::out_of_range);
  EXPECT_EQ(world.truth().drive_v, 7.2);  // truth is refreshed by the next step
  world.step();
  EXPECT_EQ(world.truth().drive_v, 0.0);
  EXPECT_EQ(board.motor.set_output(static_cast<hal::DriveMode>(9), 0), hal::Status::out_of_range);
}

TEST(SimBoard, EncoderCountsFollowTheMotor) {
  sim::World world(config_with_step(0.001));
  SimBoard sim_board(world);
  hal::Board board = sim_board.board();
  int32_t before = 0;
  ASSERT_EQ(board.encoders.read_counts(hal::Axis::q1, before), hal::Status::ok);
  board.motor.set_output(hal::DriveMode::reverse, hal::kDutyFullQ15 / 2);
  for (int i = 0; i < 300; ++i) world.step();
  int32_t after = 0;
  ASSERT_EQ(board.encoders.read_counts(hal::Axis::q1, after), hal::Status::ok);
  EXPECT_LT(after - before, -30);
  int32_t vertical = 0;
  ASSERT_EQ(board.encoders.read_counts(hal::Axis::q2, vertical), hal::Status::ok);
  EXPECT_EQ(vertical, 0);
}

TEST(SimBoard, RelayCoilMovesTheContactAfterItsOperateTime) {
  sim::World world(config_with_step(0.0005));
  SimBoard sim_board(world);
  hal::Board board = sim_board.board();
  EXPECT_EQ(board.relay_contact.read_contact(), hal::RelayContact::horizontal);
  board.relay_coil.set_energized(true);
  world.step();
  EXPECT_EQ(board.relay_contact.read_contact(), hal::RelayContact::open);
  for (int i = 0; i < 40; ++i) world.step();  // 20 ms: operate plus bounce
  EXPECT_EQ(board.relay_contact.read_contact(), hal::RelayContact::vertical);
}

TEST(SimBoard, RslAdcGivesNewSamplesWithTheDocumentedMapping) {
  sim::World world(config_with_step(0.001));
  SimBoard sim_board(world);
  hal::Board board = sim_board.board();
  hal::RslSample first{};
  ASSERT_EQ(board.rsl.read(first), hal::Status::ok);
  for (int i = 0; i < 50; ++i) world.step();
  hal::RslSample later{};
  ASSERT_EQ(board.rsl.read(later), hal::Status::ok);
  EXPECT_GT(later.seq, first.seq);
  const double dbm = (hal::kRslAdcMinCdbm + later.code * double(hal::kRslAdcSpanCdbm) / hal::kRslAdcCodeMax) / 100.0;
  EXPECT_NEAR(dbm, world.truth().rsl_meas_dbm, 0.013);
}

TEST(SimBoard, NvStorageBoundsAndPersistence) {
  sim::World world(config_with_step(0.001));
  SimBoard sim_board(world);
  hal::Board board = sim_board.board();
  const std::array<uint8_t, 4> data{1, 2, 3, 4};
  std::array<uint8_t, 4> back{};
  EXPECT_EQ(board.nv.write(board.nv.size_bytes() - 4, data.data(), 4), hal::Status::ok);
  EXPECT_EQ(board.nv.read(board.nv.size_bytes() - 4, back.data(), 4), hal::Status::ok);
  EXPECT_EQ(back, data);
  EXPECT_EQ(board.nv.write(board.nv.size_bytes() - 3, data.data(), 4), hal::Status::out_of_range);
  EXPECT_EQ(board.nv.read(SIZE_MAX, back.data(), 4), hal::Status::out_of_range);
  EXPECT_EQ(sim_board.nv().writes(), 1u);
}

TEST(SimBoard, TelemetryQueueIsBoundedAndCommandsArriveInOrder) {
  sim::World world(config_with_step(0.001));
  SimBoard sim_board(world);
  hal::Board board = sim_board.board();
  const std::array<uint8_t, 3> frame{9, 8, 7};
  EXPECT_EQ(board.telemetry.send(1, frame.data(), hal::kMaxFrameBytes + 1), hal::Status::out_of_range);
  EXPECT_EQ(board.telemetry.send(200, frame.data(), frame.size()), hal::Status::out_of_range);
  int sent = 0;
  while (board.telemetry.send(1, frame.data(), frame.size()) == hal::Status::ok) ++sent;
  EXPECT_EQ(sent, 256);
  EXPECT_EQ(sim_board.telemetry().dropped(), 1u);

  std::array<uint8_t, 8> buf{};
  std::size_t len = 0;
  EXPECT_EQ(board.commands.receive(buf.data(), buf.size(), len), hal::Status::no_data);
  sim_board.commands().deliver(frame.data(), 2);
  sim_board.commands().deliver(frame.data(), 3);
  ASSERT_EQ(board.commands.receive(buf.data(), buf.size(), len), hal::Status::ok);
  EXPECT_EQ(len, 2u);
  EXPECT_EQ(board.commands.receive(buf.data(), 2, len), hal::Status::out_of_range);  // too big: dropped
  EXPECT_EQ(board.commands.receive(buf.data(), buf.size(), len), hal::Status::no_data);
}

TEST(SimBoard, WatchdogExpiresWithoutAKickAndKeepsTheResetCause) {
  sim::World world(config_with_step(0.001));
  SimBoard sim_board(world, 0xFFFFFFF0u);  // across the counter wrap
  hal::Board board = sim_board.board();
  EXPECT_EQ(board.watchdog.reset_cause(), hal::ResetCause::power_on);
  for (uint32_t i = 0; i < 100; ++i) {
    world.step();
    board.watchdog.kick();
  }
  EXPECT_FALSE(sim_board.watchdog().expired());
  for (uint32_t i = 0; i < SimWatchdog::kTimeoutTicks; ++i) world.step();
  EXPECT_FALSE(sim_board.watchdog().expired());  // exactly the timeout: still in time
  world.step();
  EXPECT_TRUE(sim_board.watchdog().expired());
  sim_board.watchdog().reset(hal::ResetCause::watchdog);
  EXPECT_FALSE(sim_board.watchdog().expired());
  EXPECT_EQ(board.watchdog.reset_cause(), hal::ResetCause::watchdog);
}

TEST(SimBoard, HoldingBrakeActsUnlessPoweredAndReleased) {
  sim::World world(config_with_step(0.001));
  SimBoard sim_board(world);
  hal::Board board = sim_board.board();
  board.motor.set_output(hal::DriveMode::forward, hal::kDutyFullQ15);
  for (int i = 0; i < 500; ++i) world.step();
  EXPECT_FALSE(world.truth().brake_engaged);  // open loop: released
  board.brake.set_released(false);
  for (int i = 0; i < 9; ++i) world.step();
  EXPECT_FALSE(world.truth().brake_engaged);  // engaging takes 10 ms
  world.step();
  EXPECT_TRUE(world.truth().brake_engaged);
  for (int i = 0; i < 50; ++i) world.step();
  const double held_deg = world.truth().q_deg[0];
  for (int i = 0; i < 500; ++i) world.step();
  EXPECT_EQ(world.truth().q_deg[0], held_deg);  // it holds against the full drive
  board.brake.set_released(true);
  world.set_supply(false);  // but a lost supply engages it
  for (int i = 0; i < 20; ++i) world.step();
  EXPECT_TRUE(world.truth().brake_engaged);
  world.set_supply(true);
  for (int i = 0; i < 100; ++i) world.step();
  EXPECT_FALSE(world.truth().brake_engaged);
  EXPECT_GT(world.truth().q_deg[0], held_deg);
}

}  // namespace
}  // namespace aa::hal_sim
