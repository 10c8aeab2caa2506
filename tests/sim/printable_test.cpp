// Text from outside made safe for one-line messages and JSON strings.
#include "aa/sim/printable.hpp"

#include <gtest/gtest.h>

#include <string>

namespace aa::sim {
namespace {

TEST(Printable, KeepsValidUtf8AndEscapesTheRest) {
  EXPECT_EQ(printable("storm.toml"), "storm.toml");
  EXPECT_EQ(printable("r\xc3\xa9gion/\xe2\x82\xac.toml"), "r\xc3\xa9gion/\xe2\x82\xac.toml");  // é, €
  EXPECT_EQ(printable("sc\xff\xfe.toml"), "sc\\xff\\xfe.toml");
  EXPECT_EQ(printable("a\nb\tc\x7f"), "a\\x0ab\\x09c\\x7f");
  EXPECT_EQ(printable("\xc3"), "\\xc3");                  // a sequence cut short
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");         // overlong '/'
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a UTF-16 surrogate
  EXPECT_EQ(printable("\xf4\x90\x80\x80"), "\\xf4\\x90\\x80\\x80");  // above U+10FFFF
  EXPECT_EQ(printable(printable("x\xff\n")), printable("x\xff\n"));  // idempotent: escaping twice changes nothing
}

TEST(Printable, EchoCutsLongText) {
  EXPECT_EQ(echo("short"), "short");
  const std::string big(50 << 20, 'x');
  EXPECT_EQ(echo(big), std::string(64, 'x') + "... (52428800 bytes)");
  EXPECT_EQ(echo("abcdef\xff", 4), "abcd... (7 bytes)");
}

}  // namespace
}  // namespace aa::sim
