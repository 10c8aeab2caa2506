// The last good position survives resets, torn writes and corruption.
#include "aa/fw/nv_position.hpp"

#include <gtest/gtest.h>

#include "aa/hal_testing/fakes.hpp"

namespace aa::fw {
namespace {

using hal_testing::FakeClock;
using hal_testing::FakeNvStorage;  // 256 bytes, erased; writes can be torn (tear_after) or fail

TEST(NvPosition, BlankStorageHasNothing) {
  FakeClock clock;
  FakeNvStorage nv{clock};
  NvPosition store(nv);
  StoredPosition p{};
  EXPECT_FALSE(store.load(p));
}

TEST(NvPosition, SavedPositionLoadsAfterARestart) {
  FakeClock clock;
  FakeNvStorage nv{clock};
  {
    NvPosition store(nv);
    ASSERT_EQ(store.save({-2650, 1430}), hal::Status::ok);
    ASSERT_EQ(store.save({-2700, 1401}), hal::Status::ok);
  }
  NvPosition restarted(nv);
  StoredPosition p{};
  ASSERT_TRUE(restarted.load(p));
  EXPECT_EQ(p.q_mdeg[0], -2700);
  EXPECT_EQ(p.q_mdeg[1], 1401);
  // and writing on continues the sequence in the other slot
  ASSERT_EQ(restarted.save({5, 6}), hal::Status::ok);
  NvPosition again(nv);
  ASSERT_TRUE(again.load(p));
  EXPECT_EQ(p.q_mdeg[0], 5);
  EXPECT_EQ(p.q_mdeg[1], 6);
}

TEST(NvPosition, ATornWriteLeavesThePreviousPosition) {
  for (std::size_t torn = 0; torn < NvPosition::kSlotBytes; ++torn) {
    FakeClock clock;
    FakeNvStorage nv{clock};
    NvPosition store(nv);
    ASSERT_EQ(store.save({1000, 2000}), hal::Status::ok);
    nv.tear_after = torn;  // power fails after this many bytes of the next write
    store.save({3000, 4000});
    NvPosition restarted(nv);
    StoredPosition p{};
    ASSERT_TRUE(restarted.load(p)) << torn;
    EXPECT_EQ(p.q_mdeg[0], 1000) << torn;
    EXPECT_EQ(p.q_mdeg[1], 2000) << torn;
  }
}

TEST(NvPosition, ACorruptSlotIsIgnored) {
  FakeClock clock;
  FakeNvStorage nv{clock};
  NvPosition store(nv);
  ASSERT_EQ(store.save({1, 2}), hal::Status::ok);
  ASSERT_EQ(store.save({3, 4}), hal::Status::ok);
  nv.bytes[NvPosition::kSlotBytes + 7] ^= 0x10;  // a bit flips in the newer slot
  NvPosition restarted(nv);
  StoredPosition p{};
  ASSERT_TRUE(restarted.load(p));
  EXPECT_EQ(p.q_mdeg[0], 1);
  EXPECT_EQ(p.q_mdeg[1], 2);
}

TEST(NvPosition, StorageErrorsAreReported) {
  FakeClock clock;
  FakeNvStorage nv{clock};
  NvPosition store(nv);
  nv.fail = true;
  EXPECT_EQ(store.save({1, 2}), hal::Status::io_error);
  store.set_offset(250);  // the first 16-byte slot does not fit from here
  nv.fail = false;
  EXPECT_EQ(store.save({1, 2}), hal::Status::out_of_range);
}

TEST(NvPosition, Crc16IsCcittFalse) {
  const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(NvPosition::crc16(check, sizeof check), 0x29B1);  // the standard check value
}

}  // namespace
}  // namespace aa::fw
