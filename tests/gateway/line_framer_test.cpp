// Client input framing: lines up to the limit pass, a longer one is refused
// once and skipped to its end, memory stays within the capacity.
#include "aa/gw/line_framer.hpp"

#include <gtest/gtest.h>

#include <string>

namespace aa::gw {
namespace {

TEST(LineFramer, SplitsLinesAcrossFeeds) {
  LineFramer f(16, 64);
  f.feed("p\nP 1");
  auto line = f.next();
  ASSERT_TRUE(line);
  EXPECT_EQ(line->text, "p");
  EXPECT_FALSE(f.next());
  EXPECT_TRUE(f.has_partial());
  f.feed("0 5\r\n");
  line = f.next();
  ASSERT_TRUE(line);
  EXPECT_EQ(line->text, "P 10 5\r");
  EXPECT_FALSE(f.has_partial());
}

TEST(LineFramer, LineAtTheLimitPassesOneByteMoreIsRefusedOnce) {
  LineFramer f(8, 64);
  f.feed(std::string(8, 'a') + "\n");
  auto line = f.next();
  ASSERT_TRUE(line);
  EXPECT_FALSE(line->overlong);
  EXPECT_EQ(line->text.size(), 8u);

  f.feed(std::string(9, 'b') + "\np\n");
  line = f.next();
  ASSERT_TRUE(line);
  EXPECT_TRUE(line->overlong);
  line = f.next();
  ASSERT_TRUE(line);
  EXPECT_EQ(line->text, "p");  // the line after the refused one is served
}

TEST(LineFramer, EndlessLineIsRefusedOnceAndDroppedWithBoundedMemory) {
  LineFramer f(8, 32);
  int refusals = 0;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_LE(f.space(), 32u);
    f.feed(std::string(f.space(), 'x'));
    while (auto line = f.next()) refusals += line->overlong ? 1 : 0;
  }
  EXPECT_EQ(refusals, 1);
  f.feed("xx\np\n");
  auto line = f.next();
  ASSERT_TRUE(line);
  EXPECT_EQ(line->text, "p");
}

TEST(LineFramer, FeedBeyondSpaceIsCut) {
  LineFramer f(8, 16);
  f.feed(std::string(100, 'x'));
  EXPECT_EQ(f.space(), 0u);
}

}  // namespace
}  // namespace aa::gw
