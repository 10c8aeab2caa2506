// Arbitrary bytes on the firmware's command port.
//
// Input: a mount start byte, then records [delay][len lo][len hi][len bytes]
// (the last record takes what is left). Each record's bytes are one frame:
//   (a) decode_command() on it: a rejection has a reason code, an acceptance has
//       its values inside the CommandLimits;
//   (b) the frames, `delay` ticks apart, on the command port of the real
//       firmware running against sim::World: every frame gets exactly one
//       acknowledgement, in order, with the seq and kind the decoder read
//       (-1 when it did not decode) and a reason when rejected; no joint
//       passes the soft limit, whatever gains were accepted (the servo's
//       limit guard), no limit fault is raised, none touches a hard stop.
// A violated property aborts (__builtin_trap), which libFuzzer reports.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "aa/fw/commands.hpp"
#include "aa/fw/params.hpp"
#include "aa/hal/byte_port.hpp"
#include "aa/hal/channels.hpp"
#include "aa/sil/firmware_host.hpp"
#include "aa/sim/world.hpp"
#include "aamsg/command_ack_t.hpp"

namespace {

constexpr std::size_t kMaxFrames = 8;
constexpr unsigned kMaxDelayTicks = 31;
constexpr unsigned kRunTicks = 300;      // 0.3 s of sim time, long enough to move past a limit 0.1 deg away
// The command task runs every 10 ticks: the last frame is answered in time.
static_assert(kMaxFrames * kMaxDelayTicks + 20 <= kRunTicks);
constexpr std::size_t kMaxLen = 511;     // > kMaxFrameBytes: the port's too-long path too

void require(bool ok) {
  if (!ok) __builtin_trap();
}

struct Frame {
  unsigned delay_ticks;
  std::vector<uint8_t> bytes;
};

std::vector<Frame> split(const uint8_t* data, std::size_t size) {
  std::vector<Frame> frames;
  std::size_t at = 0;
  while (at < size && frames.size() < kMaxFrames) {
    const unsigned delay = data[at++] % (kMaxDelayTicks + 1);
    std::size_t len = size - at;
    if (len >= 2) {
      len = std::min<std::size_t>((data[at] | std::size_t{data[at + 1]} << 8) % (kMaxLen + 1), len - 2);
      at += 2;
    }
    frames.push_back({delay, std::vector<uint8_t>(data + at, data + at + len)});
    at += len;
  }
  return frames;
}

bool within(int32_t value, int32_t lo, int32_t hi) { return value >= lo && value <= hi; }

// Level (a): the decoder's own contract.
aa::fw::DecodedCommand check_decode(const std::vector<uint8_t>& bytes, const aa::fw::CommandLimits& limits) {
  const aa::fw::DecodedCommand d = aa::fw::decode_command(bytes.data(), bytes.size(), limits);
  if (!d.accepted) {
    require(d.reason != aa::fw::AckReason::none);
    return d;
  }
  const aa::fw::Command& c = d.command;
  require(d.reason == aa::fw::AckReason::none && d.seq == c.seq && d.kind == static_cast<int8_t>(c.kind));
  require(within(d.kind, 0, static_cast<int32_t>(aa::fw::CommandKind::commission)));
  const int64_t limit_raw = int64_t{limits.soft_limit_mdeg} * 65536 / 1000;  // Q16.16 degrees, rounded down
  switch (c.kind) {
    case aa::fw::CommandKind::go_to:
      for (const aa::fw::Q16_16 q : c.target_deg) require(q.raw() >= -limit_raw - 1 && q.raw() <= limit_raw + 1);
      break;
    case aa::fw::CommandKind::jog:
      require(c.delta_deg.raw() >= -2 * limit_raw - 1 && c.delta_deg.raw() <= 2 * limit_raw + 1);
      break;
    case aa::fw::CommandKind::set_gains:
      require(within(c.gains.kp_mv_per_deg, 1, 32768000));
      require(within(c.gains.ti_ms, 0, 60000) && within(c.gains.td_ms, 0, 10000));
      break;
    case aa::fw::CommandKind::get_param:
    case aa::fw::CommandKind::set_param:
      require(within(c.param_id, 0, static_cast<int32_t>(aa::fw::kParamCount) - 1));
      require(c.kind == aa::fw::CommandKind::get_param ||
              aa::fw::param_range_refusal(static_cast<aa::fw::ParamId>(c.param_id), c.param_value) == aa::fw::AckReason::none);
      break;
    case aa::fw::CommandKind::commission:
      for (const int32_t q : c.bearing_mdeg) require(within(q, -limits.soft_limit_mdeg, limits.soft_limit_mdeg));
      require(c.radius_mdeg > 0);
      break;
    case aa::fw::CommandKind::set_expected_rsl:
      require(within(c.expected_rsl_cdbm, -20000, 5000));
      break;
    case aa::fw::CommandKind::set_thresholds:
      require(within(c.alarm_margin_cdb, 1, 10000) && within(c.hysteresis_cdb, 0, c.alarm_margin_cdb));
      require(within(c.hold_ms, 0, 600000));
      break;
    default:
      break;
  }
  return d;
}

struct Expected {
  int32_t seq;
  int8_t kind;
  bool decoder_accepted;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // The antenna pattern (Bessel functions) makes a World and its firmware
  // configuration slow to build: each start is built once and copied.
  static const aa::fw::FirmwareConfig config = aa::sil::firmware_config_for(aa::sim::ScenarioConfig{});
  static std::array<std::optional<aa::sim::World>, 16> worlds;
  const unsigned start = data[0] & 15u;
  if (!worlds[start]) {
    // Where the mount starts: at rest, or just inside either soft limit, so a
    // move past it is one command away.
    static constexpr double kStartDeg[4] = {0.0, 43.9, -43.9, 20.0};
    aa::sim::ScenarioConfig scenario;
    scenario.mount.q1_init_deg = kStartDeg[start & 3];
    scenario.mount.q2_init_deg = kStartDeg[start >> 2];
    worlds[start].emplace(scenario);
  }
  aa::sim::World world = *worlds[start];
  const std::vector<Frame> frames = split(data + 1, size - 1);
  aa::sil::FirmwareHost host(world, config);
  require(host.ok());

  std::vector<Expected> expected;
  for (const Frame& f : frames) {
    const aa::fw::DecodedCommand d = check_decode(f.bytes, config.commands);
    // A frame longer than the port's buffer is refused before it is decoded.
    if (f.bytes.size() > aa::hal::kMaxFrameBytes) {
      expected.push_back({-1, -1, false});
    } else {
      expected.push_back({d.seq, d.kind, d.accepted});
    }
  }

  const double soft_limit_deg = config.commands.soft_limit_mdeg / 1000.0;
  // A goto to the limit itself may settle a hair past it: the servo's in-position window.
  const double tolerance_deg = std::max(config.servo[0].in_position_deg.raw(), config.servo[1].in_position_deg.raw()) / 65536.0;
  std::size_t next = 0;
  std::size_t acks = 0;
  unsigned due = frames.empty() ? 0 : frames[0].delay_ticks;
  for (unsigned tick = 0; tick < kRunTicks; ++tick) {
    while (next < frames.size() && tick == due) {  // frames with no delay between them arrive in the same tick
      host.send_bytes(frames[next].bytes.data(), frames[next].bytes.size());
      if (++next < frames.size()) due += frames[next].delay_ticks;
    }
    for (const auto& frame : host.step()) {
      if (frame.channel != static_cast<uint8_t>(aa::hal::Channel::command_ack)) continue;
      aamsg::command_ack_t ack;
      require(ack.decode(frame.bytes.data(), 0, static_cast<int>(frame.bytes.size())) > 0);
      require(acks < next);  // only frames already delivered are answered, each once
      const Expected& e = expected[acks++];
      require(ack.seq == e.seq && ack.kind == e.kind);
      require(ack.result == aamsg::command_ack_t::RESULT_ACCEPTED || ack.result == aamsg::command_ack_t::RESULT_REJECTED);
      const bool accepted = ack.result == aamsg::command_ack_t::RESULT_ACCEPTED;
      // The code on the wire, the text the host fills in from it.
      require(accepted ? ack.reason_code == 0 && ack.reason.empty() : ack.reason_code != 0 && !ack.reason.empty());
      require(!accepted || e.decoder_accepted);  // the firmware never accepts what the decoder refused
    }
    const aa::sim::PlantTruth& truth = world.truth();
    for (const double q : truth.q_deg) require(std::fabs(q) <= soft_limit_deg + tolerance_deg);
    require(truth.hard_stop_contacts == 0);
  }
  require(acks == frames.size());
  require(host.firmware().faults().record(aa::fw::FaultKind::limit).raised == 0);
  return 0;
}
