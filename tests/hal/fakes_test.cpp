// hal/testing's fakes record what the firmware does to each interface, with
// the tick it happened at: the firmware on a FakeBoard for 100 ticks.
#include "aa/hal_testing/fakes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "aa/fw/config.hpp"
#include "aa/fw/firmware.hpp"

namespace aa::hal_testing {
namespace {

class FirmwareOnFakes : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(firmware.init(fw::default_firmware_config()).ok()); }
  void run_ticks(uint32_t n) {
    for (uint32_t i = 0; i < n; ++i) {
      firmware.tick();
      fake.clock.advance();
    }
  }
  FakeBoard fake;
  fw::Firmware firmware{fake.board};
};

TEST_F(FirmwareOnFakes, TheServoTaskKicksTheWatchdogAndReadsBothEncodersEveryTick) {
  run_ticks(100);
  std::vector<uint32_t> every_tick(100);
  for (uint32_t t = 0; t < 100; ++t) every_tick[t] = t;
  EXPECT_EQ(fake.watchdog.kicks, every_tick);
  // Both encoders every tick (the relay switch reads them too, when it checks for a stop).
  for (uint32_t t = 0; t < 100; ++t) {
    for (const hal::Axis axis : {hal::Axis::q1, hal::Axis::q2}) {
      const Stamped<hal::Axis> read{t, axis};
      EXPECT_NE(std::find(fake.encoders.reads.begin(), fake.encoders.reads.end(), read), fake.encoders.reads.end()) << t;
    }
  }
}

TEST_F(FirmwareOnFakes, InitCoastsAndBrakesBeforeTheFirstTick) {
  ASSERT_FALSE(fake.motor.outputs.empty());
  EXPECT_EQ(fake.motor.outputs.front(), (Stamped<FakeMotorDriver::Output>{0, {hal::DriveMode::coast, 0}}));
  ASSERT_FALSE(fake.brake.released.empty());
  EXPECT_EQ(fake.brake.released.front(), (Stamped<bool>{0, false}));
}

TEST_F(FirmwareOnFakes, StatusRecordsGoOutAt20HzOnTheTelemetryTasksTicks) {
  run_ticks(100);
  std::vector<uint32_t> servo_status_ticks;
  for (const auto& f : fake.telemetry.frames) {
    if (f.value.channel == static_cast<uint8_t>(hal::Channel::servo_status)) servo_status_ticks.push_back(f.tick);
  }
  EXPECT_EQ(servo_status_ticks, (std::vector<uint32_t>{7, 57}));  // period 50, offset 7
}

TEST_F(FirmwareOnFakes, ACommandIsAcknowledgedOnTheCommandTasksTick) {
  const uint8_t garbage[] = {1, 2, 3};
  fake.commands.queued.emplace_back(garbage, garbage + sizeof garbage);
  run_ticks(20);
  std::vector<uint32_t> ack_ticks;
  for (const auto& f : fake.telemetry.frames) {
    if (f.value.channel == static_cast<uint8_t>(hal::Channel::command_ack)) ack_ticks.push_back(f.tick);
  }
  EXPECT_EQ(ack_ticks, (std::vector<uint32_t>{3}));  // period 10, offset 3: one ack (a rejection)
  EXPECT_EQ(firmware.commands_rejected(), 1u);
}

TEST(FakeNvStorage, RecordsWritesAndTearsThemOnRequest) {
  FakeClock clock;
  FakeNvStorage nv(clock, 8);
  const uint8_t data[4] = {1, 2, 3, 4};
  clock.now = 42;
  nv.tear_after = 2;
  ASSERT_EQ(nv.write(2, data, 4), hal::Status::ok);
  EXPECT_EQ(nv.bytes, (std::vector<uint8_t>{0xFF, 0xFF, 1, 2, 0xFF, 0xFF, 0xFF, 0xFF}));
  EXPECT_EQ(nv.writes, (std::vector<Stamped<FakeNvStorage::Write>>{{42, {2, 4}}}));
  EXPECT_EQ(nv.write(6, data, 4), hal::Status::out_of_range);
  nv.fail = true;
  EXPECT_EQ(nv.write(0, data, 1), hal::Status::io_error);
  EXPECT_EQ(nv.writes.size(), 1u);
}

TEST(FakeTelemetryPort, DropsAndCountsBeyondItsCapacity) {
  FakeClock clock;
  FakeTelemetryPort port(clock, 1);
  const uint8_t byte = 0;
  EXPECT_EQ(port.send(0, &byte, 1), hal::Status::ok);
  EXPECT_EQ(port.room_frames(), 0u);
  EXPECT_EQ(port.send(0, &byte, 1), hal::Status::io_error);
  EXPECT_EQ(port.dropped, 1u);
  EXPECT_EQ(port.send(hal::kChannelCount, &byte, 1), hal::Status::out_of_range);
}

}  // namespace
}  // namespace aa::hal_testing
