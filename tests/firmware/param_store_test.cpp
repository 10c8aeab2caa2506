// The parameter store keeps what operators set across restarts, survives a
// torn write, and reports a blank, corrupt or foreign store (the
// configuration's values are then in force).
#include "aa/fw/param_store.hpp"

#include <gtest/gtest.h>

#include "aa/fw/nv_position.hpp"
#include "aa/hal_testing/fakes.hpp"

namespace aa::fw {
namespace {

using hal_testing::FakeClock;
using hal_testing::FakeNvStorage;  // 256 bytes, erased; writes can be torn (tear_after) or fail

constexpr std::size_t kBase = 64;  // FirmwareConfig::nv_params_offset's default

StoredParams with(ParamId id, int32_t value, StoredParams p = {}) {
  p.set |= param_bit(id);
  p.value[index(id)] = value;
  return p;
}

ParamStoreState load(FakeNvStorage& nv, StoredParams& out) {
  ParamStore store(nv);
  store.set_offset(kBase);
  return store.load(out);
}

TEST(ParamStore, BlankStorageHoldsNothing) {
  FakeClock clock;
  FakeNvStorage nv{clock};
  StoredParams p = with(ParamId::hold, 5);
  EXPECT_EQ(load(nv, p), ParamStoreState::blank);
  EXPECT_EQ(p.set, 0u);
}

TEST(ParamStore, SavedValuesLoadAfterARestartAndTheNewestWins) {
  FakeClock clock;
  FakeNvStorage nv{clock};
  {
    ParamStore store(nv);
    store.set_offset(kBase);
    ASSERT_EQ(store.save(with(ParamId::q1_kp, 12345)), hal::Status::ok);
    ASSERT_EQ(store.save(with(ParamId::alarm_margin, 150, with(ParamId::q1_kp, 23456))), hal::Status::ok);
  }
  StoredParams p{};
  ASSERT_EQ(load(nv, p), ParamStoreState::loaded);
  EXPECT_EQ(p.set, param_bit(ParamId::q1_kp) | param_bit(ParamId::alarm_margin));
  EXPECT_EQ(p.value[index(ParamId::q1_kp)], 23456);
  EXPECT_EQ(p.value[index(ParamId::alarm_margin)], 150);
  // Every byte it wrote is in its two slots, after the position's 32 bytes.
  for (const auto& w : nv.writes) {
    EXPECT_GE(w.value.offset, kBase);
    EXPECT_LE(w.value.offset + w.value.len, kBase + 2 * ParamStore::kSlotBytes);
  }
}

TEST(ParamStore, ATornWriteLeavesThePreviousValues) {
  for (std::size_t torn = 0; torn < ParamStore::kSlotBytes; ++torn) {
    FakeClock clock;
    FakeNvStorage nv{clock};
    ParamStore store(nv);
    store.set_offset(kBase);
    ASSERT_EQ(store.save(with(ParamId::q2_td, 100)), hal::Status::ok);
    nv.tear_after = torn;  // power fails after this many bytes of the next write
    store.save(with(ParamId::q2_td, 900));
    StoredParams p{};
    ASSERT_EQ(load(nv, p), ParamStoreState::loaded) << torn;
    EXPECT_EQ(p.value[index(ParamId::q2_td)], 100) << torn;
  }
}

TEST(ParamStore, ACorruptCrcInBothSlotsMeansDefaults) {
  FakeClock clock;
  FakeNvStorage nv{clock};
  ParamStore store(nv);
  store.set_offset(kBase);
  ASSERT_EQ(store.save(with(ParamId::hold, 1000)), hal::Status::ok);
  ASSERT_EQ(store.save(with(ParamId::hold, 2000)), hal::Status::ok);
  StoredParams p{};
  nv.bytes[kBase + 20] ^= 0x01;  // a value bit of slot 0: its CRC no longer matches
  ASSERT_EQ(load(nv, p), ParamStoreState::loaded);  // slot 1 still good
  EXPECT_EQ(p.value[index(ParamId::hold)], 2000);
  nv.bytes[kBase + ParamStore::kSlotBytes + ParamStore::kSlotBytes - 1] ^= 0x80;  // slot 1's CRC byte
  EXPECT_EQ(load(nv, p), ParamStoreState::corrupt);
  EXPECT_EQ(p.set, 0u);
  // and the next save starts afresh, readable again
  ASSERT_EQ(store.load(p), ParamStoreState::corrupt);
  ASSERT_EQ(store.save(with(ParamId::hold, 3000)), hal::Status::ok);
  ASSERT_EQ(load(nv, p), ParamStoreState::loaded);
  EXPECT_EQ(p.value[index(ParamId::hold)], 3000);
}

TEST(ParamStore, AnotherVersionMeansDefaults) {
  FakeClock clock;
  FakeNvStorage nv{clock};
  ParamStore store(nv);
  store.set_offset(kBase);
  ASSERT_EQ(store.save(with(ParamId::q1_ti, 500)), hal::Status::ok);
  // The record another table would write: version 2, its CRC good.
  nv.bytes[kBase + 2] = ParamStore::kVersion + 1;
  const std::size_t crc_at = kBase + ParamStore::kSlotBytes - 2;
  const uint16_t crc = NvPosition::crc16(&nv.bytes[kBase], ParamStore::kSlotBytes - 2);
  nv.bytes[crc_at] = static_cast<uint8_t>(crc & 0xFF);
  nv.bytes[crc_at + 1] = static_cast<uint8_t>(crc >> 8);
  StoredParams p{};
  EXPECT_EQ(load(nv, p), ParamStoreState::other_version);
  EXPECT_EQ(p.set, 0u);
  // A table of another length (same version number) is another version too.
  nv.bytes[kBase + 2] = ParamStore::kVersion;
  nv.bytes[kBase + 3] = static_cast<uint8_t>(kParamCount + 1);
  EXPECT_EQ(load(nv, p), ParamStoreState::other_version);
}

TEST(ParamStore, AFailedWriteIsReportedAndChangesNothing) {
  FakeClock clock;
  FakeNvStorage nv{clock};
  ParamStore store(nv);
  store.set_offset(kBase);
  ASSERT_EQ(store.save(with(ParamId::q1_kp, 1)), hal::Status::ok);
  nv.fail = true;
  EXPECT_EQ(store.save(with(ParamId::q1_kp, 2)), hal::Status::io_error);
  nv.fail = false;
  StoredParams p{};
  ASSERT_EQ(load(nv, p), ParamStoreState::loaded);
  EXPECT_EQ(p.value[index(ParamId::q1_kp)], 1);
}

TEST(ParamStore, StorageTooSmallIsCorruptNotACrash) {
  FakeClock clock;
  FakeNvStorage nv{clock, 80};
  StoredParams p{};
  EXPECT_EQ(load(nv, p), ParamStoreState::corrupt);
}

}  // namespace
}  // namespace aa::fw
