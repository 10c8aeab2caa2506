// The rotctld line protocol: parsing requests as Hamlib 4.5's clients send
// them and rendering replies byte for byte as rotctld 4.5.4 answers them.
#include "aa/gw/rotctl_protocol.hpp"

#include <gtest/gtest.h>

#include <string>

namespace aa::gw {
namespace {

RotRequest parsed_ok(std::string_view line) {
  const ParseResult r = parse_request(line);
  EXPECT_EQ(r.status, ParseStatus::ok) << line;
  return r.request;
}

TEST(RotctlParse, ShortAndLongFormsOfEveryCommand) {
  const std::pair<const char*, RotCommand> cases[] = {
      {"p", RotCommand::get_pos},       {"\\get_pos", RotCommand::get_pos},     {"P 10 5", RotCommand::set_pos},
      {"\\set_pos 10 5", RotCommand::set_pos}, {"S", RotCommand::stop},       {"\\stop", RotCommand::stop},
      {"K", RotCommand::park},          {"\\park", RotCommand::park},           {"M 8 50", RotCommand::move},
      {"\\move 16 -1", RotCommand::move}, {"_", RotCommand::get_info},        {"\\get_info", RotCommand::get_info},
      {"\\dump_state", RotCommand::dump_state}, {"1", RotCommand::dump_caps}, {"\\dump_caps", RotCommand::dump_caps},
      {"q", RotCommand::quit},          {"Q", RotCommand::quit},                {"\\quit", RotCommand::quit},
  };
  for (const auto& [line, command] : cases) {
    const RotRequest r = parsed_ok(line);
    EXPECT_EQ(r.command, command) << line;
    EXPECT_EQ(r.separator, 0) << line;
  }
}

TEST(RotctlParse, SetPosTakesDotAndCommaDecimalsAndCrLf) {
  RotRequest r = parsed_ok("P 10.000000 5.000000");
  EXPECT_DOUBLE_EQ(r.az_deg, 10.0);
  EXPECT_DOUBLE_EQ(r.el_deg, 5.0);
  r = parsed_ok("P 10,5 20,25\r");  // Gpredict in a comma locale, from a telnet-like client
  EXPECT_DOUBLE_EQ(r.az_deg, 10.5);
  EXPECT_DOUBLE_EQ(r.el_deg, 20.25);
  r = parsed_ok("  P\t-3.5   +1e1 ");
  EXPECT_DOUBLE_EQ(r.az_deg, -3.5);
  EXPECT_DOUBLE_EQ(r.el_deg, 10.0);
}

TEST(RotctlParse, MalformedArgumentsOfAKnownCommandAreBadArgument) {
  for (const char* line : {"P", "P 10", "P 10 5 7", "P nan 5", "P inf 0", "P 1.2.3 0", "P 1,2,3 0", "P 0x10 0",
                           "P 10 5deg", "P +-1 0", "P - 0", "M 3 50", "M 8 0", "M 8 101", "M 8", "M 8.0 50", "p 1"}) {
    const ParseResult r = parse_request(line);
    EXPECT_EQ(r.status, ParseStatus::bad_argument) << line;
  }
}

TEST(RotctlParse, UnknownAndBlankLinesGetNoReply) {
  EXPECT_EQ(parse_request("").status, ParseStatus::empty);
  EXPECT_EQ(parse_request(" \t\r").status, ParseStatus::empty);
  for (const char* line : {"x", "pp", "\\get_poss", "\\", "+", "R", "\\set_conf a b"}) {
    EXPECT_EQ(parse_request(line).status, ParseStatus::unknown) << line;
  }
  EXPECT_EQ(parse_request(std::string_view("p\0", 2)).status, ParseStatus::unknown);
}

TEST(RotctlParse, ExtendedPrefixesSetTheSeparator) {
  EXPECT_EQ(parsed_ok("+p").separator, '\n');
  EXPECT_EQ(parsed_ok(";p").separator, ';');
  EXPECT_EQ(parsed_ok("|\\get_pos").separator, '|');
  EXPECT_EQ(parsed_ok(",S").separator, ',');
  const RotRequest r = parsed_ok("+\\set_pos 90 45");
  EXPECT_EQ(r.command, RotCommand::set_pos);
  EXPECT_EQ(r.args, (std::vector<std::string>{"90", "45"}));
}

const Reply kPosition{Rprt::ok, {{"Azimuth", "21.01"}, {"Elevation", "12.59"}}};

TEST(RotctlRender, NormalProtocolAsRotctld) {
  EXPECT_EQ(render_reply(parsed_ok("p"), kPosition), "21.01\n12.59\n");
  EXPECT_EQ(render_reply(parsed_ok("p"), Reply{Rprt::not_available, {}}), "RPRT -11\n");
  EXPECT_EQ(render_reply(parsed_ok("P 10 5"), Reply{}), "RPRT 0\n");
  EXPECT_EQ(render_reply(parsed_ok("P 10 5"), Reply{Rprt::invalid_parameter, {}}), "RPRT -1\n");
  EXPECT_EQ(render_reply(parsed_ok("S"), Reply{Rprt::rejected, {}}), "RPRT -9\n");
  EXPECT_EQ(render_reply(parsed_ok("_"), Reply{Rprt::ok, {{"Info", "Dummy rotator"}}}), "Dummy rotator\n");
  EXPECT_EQ(render_reply(parsed_ok("\\dump_state"), Reply{Rprt::ok, {{"", "1"}, {"", "done"}}}), "1\ndone\n");
  EXPECT_EQ(render_reply(parsed_ok("1"), Reply{Rprt::ok, {{"", "Caps"}}}), "Caps\nRPRT 0\n");
}

TEST(RotctlRender, ExtendedProtocolAsRotctld) {
  EXPECT_EQ(render_reply(parsed_ok("+p"), kPosition), "get_pos:\nAzimuth: 21.01\nElevation: 12.59\nRPRT 0\n");
  EXPECT_EQ(render_reply(parsed_ok(";p"), kPosition), "get_pos:;Azimuth: 21.01;Elevation: 12.59;RPRT 0\n");
  EXPECT_EQ(render_reply(parsed_ok("+P 90 45"), Reply{}), "set_pos: 90 45\nRPRT 0\n");
  EXPECT_EQ(render_reply(parsed_ok("+P 90 45"), Reply{Rprt::rejected, {}}), "set_pos: 90 45\nRPRT -9\n");
  EXPECT_EQ(render_reply(parsed_ok("+S"), Reply{}), "stop:\nRPRT 0\n");
  EXPECT_EQ(render_reply(parsed_ok("+K"), Reply{}), "park:\nRPRT 0\n");
  EXPECT_EQ(render_reply(parsed_ok("+_"), Reply{Rprt::ok, {{"Info", "Dummy rotator"}}}), "get_info:\nInfo: Dummy rotator\nRPRT 0\n");
  EXPECT_EQ(render_reply(parsed_ok("+p"), Reply{Rprt::not_available, {}}), "get_pos:\nRPRT -11\n");
  EXPECT_EQ(render_overlong_reply(), "RPRT -8\n");
}

TEST(RotctlRender, EchoedArgumentsCarryNoControlBytesNorTheSeparator) {
  // Found by rotctl_fuzz: an argument holding the separator and "RPRT" read as a second reply field.
  const ParseResult semicolon = parse_request(";P a;RPRT 5");
  ASSERT_EQ(semicolon.status, ParseStatus::bad_argument);
  EXPECT_EQ(render_reply(semicolon.request, Reply{Rprt::invalid_parameter, {}}), "set_pos: a?RPRT 5;RPRT -1\n");
  const ParseResult escape = parse_request("+P \x1b[2J 0");
  ASSERT_EQ(escape.status, ParseStatus::bad_argument);
  EXPECT_EQ(render_reply(escape.request, Reply{Rprt::invalid_parameter, {}}), "set_pos: ?[2J 0\nRPRT -1\n");
}

}  // namespace
}  // namespace aa::gw
