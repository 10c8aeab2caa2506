#include "aa/pil/pil_link.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace aa::pil {
namespace {

using hal_pil::MessageType;

// A reply the image is still computing can take long on a loaded machine;
// a link that stays silent this long means the image is dead.
constexpr int kDeadImageMs = 20000;
// After a damaged message, the rest of the reply gets this long to arrive.
constexpr int kAfterErrorMs = 300;
// How long to wait for a whole actuators message in one wake-up before
// taking bytes as they come.
constexpr int kLowWaterMs = 50;

}  // namespace

PilLink::PilLink(const QemuOptions& qemu, const fw::FirmwareConfig& config, uint32_t corrupt_every)
    : qemu_(qemu), corrupt_every_(corrupt_every) {
  payload_.assign(reinterpret_cast<const uint8_t*>(&config), reinterpret_cast<const uint8_t*>(&config) + sizeof config);
  hal_pil::Actuators ignored;
  if (!request(MessageType::config, nullptr, ignored, nullptr)) {
    throw std::runtime_error("pil: the image did not take the firmware configuration (" + std::to_string(sizeof config) +
                             " bytes here; a different layout on the image?)");
  }
}

hal_pil::Sensors PilLink::sample(hal_sim::SimBoard& board) const {
  hal::Board hb = board.board();
  hal_pil::Sensors s;
  s.ticks = hb.clock.ticks();
  for (std::size_t a = 0; a < hal::kAxisCount; ++a) {
    s.encoder_status[a] = hb.encoders.read_counts(static_cast<hal::Axis>(a), s.encoder_counts[a]);
  }
  hal::RslSample rsl{};
  s.rsl_status = hb.rsl.read(rsl);
  s.rsl_code = rsl.code;
  s.rsl_seq = rsl.seq;
  s.relay_contact = hb.relay_contact.read_contact();
  s.limits_pressed = hb.limits.read_pressed();
  s.commands_lost = hb.commands.lost_frames();
  s.telemetry_room = static_cast<uint16_t>(std::min<std::size_t>(hb.telemetry.room_frames(), UINT16_MAX));
  s.overrun_extra_us = board.cycles().extra_us_per_read();
  s.reset_cause = hb.watchdog.reset_cause();
  return s;
}

fw::ConfigError PilLink::reset(hal_sim::SimBoard& board) {
  payload_.assign(hal_pil::kFullSensorsBytes, 0);
  hal_pil::Writer w(payload_.data(), payload_.size());
  const hal_pil::Sensors in = sample(board);
  hal_pil::put(w, in, last_sent_, hal_pil::kSensorsFull);
  last_sent_ = in;
  need_full_ = false;
  hal_pil::Actuators a;
  std::vector<uint8_t> tail;
  if (!request(MessageType::reset, &board, a, &tail)) {
    need_full_ = true;
    return {fw::ConfigPart::pil, fw::ConfigField::reset, fw::ConfigWhy::lost_on_link, false, 0, 0};
  }
  apply(a, board);
  hal_pil::Reader r(tail.data(), tail.size());
  const bool ok = r.u8() != 0;
  fw::ConfigError e;
  e.numeric = r.u8() != 0;
  e.value = r.i32();
  e.limit = r.i32();
  e.part = static_cast<fw::ConfigPart>(r.u8());
  e.field = static_cast<fw::ConfigField>(r.u8());
  e.reason = static_cast<fw::ConfigWhy>(r.u8());
  if (ok) return {};
  return e;
}

void PilLink::tick(hal_sim::SimBoard& board) {
  payload_.assign(hal_pil::kMaxPayloadBytes, 0);
  hal_pil::Writer w(payload_.data(), payload_.size());
  const hal_pil::Sensors in = sample(board);
  hal_pil::put(w, in, last_sent_, need_full_ ? hal_pil::kSensorsFull : 0);
  last_sent_ = in;
  need_full_ = false;
  // The command frames waiting on the host, as many as the image's queue
  // has room for and the message can carry.
  const std::size_t count_at = w.size();
  w.u8(0);
  uint8_t count = 0;
  uint8_t frame[hal::kMaxFrameBytes];
  while (count < slots_free_ && hal_pil::kMaxPayloadBytes - w.size() >= 2 + hal::kMaxFrameBytes &&
         board.commands().pending_frames() > 0) {
    std::size_t len = 0;
    if (board.commands().receive(frame, sizeof frame, len) != hal::Status::ok) continue;
    w.u16(static_cast<uint16_t>(len));
    w.bytes(frame, len);
    ++count;
  }
  payload_[count_at] = count;
  payload_.resize(w.size());
  hal_pil::Actuators a;
  if (request(MessageType::tick, &board, a, nullptr)) {
    apply(a, board);
  } else {
    need_full_ = true;
    board.commands().add_lost(count);  // they went with the lost request
  }
}

void PilLink::read_status() {
  payload_.clear();
  hal_pil::Actuators ignored;
  std::vector<uint8_t> tail;
  if (!request(MessageType::status, nullptr, ignored, &tail)) return;
  hal_pil::Reader r(tail.data(), tail.size());
  stats_.stack_high_water_bytes = r.u32();
  stats_.stack_size_bytes = r.u32();
}

void PilLink::apply(const hal_pil::Actuators& a, hal_sim::SimBoard& board) {
  hal::Board hb = board.board();
  if ((a.written & hal_pil::kWroteBridge) != 0) hb.motor.set_output(static_cast<hal::DriveMode>(a.bridge_mode), a.bridge_duty_q15);
  if ((a.written & hal_pil::kWroteCoil) != 0) hb.relay_coil.set_energized(a.coil != 0);
  if ((a.written & hal_pil::kWroteBrake) != 0) hb.brake.set_released(a.brake_released != 0);
  if ((a.written & hal_pil::kKickedWatchdog) != 0) hb.watchdog.kick();
  slots_free_ = a.command_slots_free;
  probe_ = a.probe;
  stats_.image_rx_errors = a.rx_errors;
  stats_.image_cycles_per_us = a.cycles_per_us;
  uint32_t tick = 0;
  for (std::size_t i = 0; i < hal_pil::kTaskSlots; ++i) {
    if ((a.tasks_ran & (1u << i)) == 0) continue;
    stats_.task_cycles[i].push_back(a.task_cycles[i]);
    tick += a.task_cycles[i];
  }
  if (a.tasks_ran != 0) stats_.tick_cycles.push_back(tick);
}

void PilLink::set_low_water(std::size_t bytes) {
  if (bytes == low_water_) return;
  const int value = static_cast<int>(bytes);
  ::setsockopt(qemu_.fd(), SOL_SOCKET, SO_RCVLOWAT, &value, sizeof value);
  low_water_ = bytes;
}

void PilLink::send(MessageType type) {
  out_.resize(hal_pil::kMaxMessageBytes);
  const std::size_t n = hal_pil::encode(type, seq_, payload_.data(), payload_.size(), out_.data());
  if (type == MessageType::tick || type == MessageType::reset) ++stats_.requests;
  if (corrupt_every_ != 0 && stats_.requests % corrupt_every_ == 0 && type == MessageType::tick) {
    out_[hal_pil::kHeaderBytes] ^= 0x01;  // a payload bit: the image sees a bad CRC
    ++stats_.corrupted_on_purpose;
  }
  for (std::size_t done = 0; done < n;) {
    const ssize_t k = ::send(qemu_.fd(), out_.data() + done, n - done, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) throw std::runtime_error(std::string("pil: the link to the image broke: ") + std::strerror(errno));
    done += static_cast<std::size_t>(k);
  }
  stats_.bytes_to_image += n;
}

bool PilLink::request(MessageType type, hal_sim::SimBoard* board, hal_pil::Actuators& out, std::vector<uint8_t>* tail) {
  const auto start = std::chrono::steady_clock::now();
  ++seq_;
  send(type);
  uint16_t telemetry = 0;
  bool damaged = false;
  uint8_t buf[4096];
  const auto finish = [&](bool got) {
    stats_.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return got;
  };
  // A reply is at least its actuators message: wake up once for that many
  // bytes, not once per byte as QEMU's UART writes them.
  // Shorter replies (config_ok, a refusal) end the wait at kLowWaterMs.
  const bool short_reply = type == MessageType::config || type == MessageType::status;
  // (the servo task runs in every tick of a configured firmware: its work is in every reply).
  set_low_water(short_reply ? 1 : hal_pil::kHeaderBytes + hal_pil::kMinActuatorsBytes + 4 + hal_pil::kCrcBytes);
  int silent_ms = 0;
  for (;;) {
    pollfd p{qemu_.fd(), POLLIN, 0};
    const int wait_ms = low_water_ > 1 ? kLowWaterMs : damaged ? kAfterErrorMs : kDeadImageMs;
    const int ready = ::poll(&p, 1, wait_ms);
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) {
      silent_ms += wait_ms;
      if (low_water_ > 1) {
        set_low_water(1);
        continue;
      }
      if (damaged) {
        ++stats_.lost_replies;
        return finish(false);
      }
      throw std::runtime_error("pil: no reply from the image within " + std::to_string(silent_ms / 1000) + " s");
    }
    const ssize_t n = ::recv(qemu_.fd(), buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error("pil: the image closed the link");
    set_low_water(1);
    stats_.bytes_from_image += static_cast<uint64_t>(n);
    for (ssize_t i = 0; i < n; ++i) {
      const uint32_t errors_before = reader_.errors();
      const bool whole = reader_.push(buf[i]);
      if (reader_.errors() != errors_before) {
        ++stats_.host_rx_errors;
        damaged = true;
      }
      if (!whole) continue;
      const auto& m = reader_.message();
      // A damaged request's number cannot be trusted: the refusal answers
      // the one request in flight, whatever number it carries.
      const bool bad_frame = m.type == MessageType::refused && m.len >= 1 &&
                             m.payload[0] == static_cast<uint8_t>(hal_pil::RefusalReason::bad_frame);
      if (bad_frame) {
        ++stats_.lost_requests;
        return finish(false);
      }
      if (m.seq != seq_) {
        ++stats_.sequence_errors;
        continue;
      }
      switch (m.type) {
        case MessageType::telemetry:
          ++telemetry;
          ++stats_.telemetry_frames;
          if (board != nullptr && m.len >= 1) board->board().telemetry.send(m.payload[0], m.payload + 1, m.len - 1);
          break;
        case MessageType::config_ok:
          return finish(type == MessageType::config);
        case MessageType::status:
          if (tail != nullptr) tail->assign(m.payload, m.payload + m.len);
          return finish(type == MessageType::status);
        case MessageType::refused:
          return finish(false);
        case MessageType::actuators: {
          hal_pil::Reader r(m.payload, m.len);
          out = hal_pil::get_actuators(r, last_reply_);
          last_reply_ = out;
          if (tail != nullptr) tail->assign(r.here(), r.here() + r.remaining());
          ++stats_.replies;
          if (out.telemetry_frames > telemetry) stats_.telemetry_missing += out.telemetry_frames - telemetry;
          if (!r.ok()) ++stats_.lost_replies;  // too short for its type
          return finish(r.ok());
        }
        default:
          ++stats_.sequence_errors;
          break;
      }
    }
  }
}

}  // namespace aa::pil
