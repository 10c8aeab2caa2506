#include "aa/ground/reason_text.hpp"

#include <cstring>
#include <iterator>

#include "aa/fw/fault_monitor.hpp"
#include "aa/hal/channels.hpp"
#include "aamsg/align_event_t.hpp"
#include "aamsg/command_ack_t.hpp"
#include "aamsg/fault_event_t.hpp"

namespace aa::fw {
namespace {

#define AA_FW_REASON_TEXT(name, text) text,
constexpr const char* kAlignReasons[] = {AA_FW_ALIGN_REASONS(AA_FW_REASON_TEXT)};
constexpr const char* kAckReasons[] = {AA_FW_ACK_REASONS(AA_FW_REASON_TEXT)};
constexpr const char* kConfigParts[] = {AA_FW_CONFIG_PARTS(AA_FW_REASON_TEXT)};
constexpr const char* kConfigFields[] = {AA_FW_CONFIG_FIELDS(AA_FW_REASON_TEXT)};
constexpr const char* kConfigWhys[] = {AA_FW_CONFIG_WHYS(AA_FW_REASON_TEXT)};
#undef AA_FW_REASON_TEXT

template <typename Reason, std::size_t N>
const char* text_in(const char* const (&texts)[N], Reason r) {
  const auto i = static_cast<std::size_t>(r);
  return i < N ? texts[i] : "";
}

// Decodes bytes as Message, lets fill change it, encodes it back when it did.
template <typename Message, typename Fill>
bool refill(std::vector<uint8_t>& bytes, Fill fill) {
  Message m;
  const int len = static_cast<int>(bytes.size());
  if (m.decode(bytes.data(), 0, len) != len) return false;
  if (!fill(m)) return true;
  std::vector<uint8_t> out(static_cast<std::size_t>(m.getEncodedSize()));
  if (m.encode(out.data(), 0, static_cast<int>(out.size())) < 0) return false;
  bytes = std::move(out);
  return true;
}

}  // namespace

const char* reason_text(AlignReason r) { return text_in(kAlignReasons, r); }
const char* reason_text(AckReason r) { return text_in(kAckReasons, r); }
const char* reason_text(ConfigPart p) { return text_in(kConfigParts, p); }
const char* reason_text(ConfigField f) { return text_in(kConfigFields, f); }
const char* reason_text(ConfigWhy w) { return text_in(kConfigWhys, w); }

std::size_t align_reason_count() { return std::size(kAlignReasons); }
std::size_t ack_reason_count() { return std::size(kAckReasons); }
std::size_t config_part_count() { return std::size(kConfigParts); }
std::size_t config_field_count() { return std::size(kConfigFields); }
std::size_t config_why_count() { return std::size(kConfigWhys); }

std::string config_key(const ConfigError& e) {
  return std::string(reason_text(e.part)) + "." + reason_text(e.field);
}

bool find_param(const char* part, const char* field, ParamId& out) {
  if (part == nullptr || field == nullptr) return false;
  for (std::size_t i = 0; i < kParamCount; ++i) {
    if (std::strcmp(reason_text(kParams[i].part), part) == 0 && std::strcmp(reason_text(kParams[i].field), field) == 0) {
      out = static_cast<ParamId>(i);
      return true;
    }
  }
  return false;
}

std::string param_key(ParamId id) {
  const ParamInfo& p = param_info(id);
  return std::string(reason_text(p.part)) + "." + reason_text(p.field);
}

bool fill_reason_text(uint8_t channel, std::vector<uint8_t>& bytes) {
  switch (static_cast<hal::Channel>(channel)) {
    case hal::Channel::align_event:
      return refill<aamsg::align_event_t>(bytes, [](aamsg::align_event_t& e) {
        if (!e.reason.empty() || e.reason_code == 0) return false;
        e.reason = reason_text(static_cast<AlignReason>(e.reason_code));
        return true;
      });
    case hal::Channel::command_ack:
      return refill<aamsg::command_ack_t>(bytes, [](aamsg::command_ack_t& a) {
        if (!a.reason.empty() || a.reason_code == 0) return false;
        a.reason = reason_text(static_cast<AckReason>(a.reason_code));
        return true;
      });
    case hal::Channel::fault_event:
      return refill<aamsg::fault_event_t>(bytes, [](aamsg::fault_event_t& e) {
        if (!e.reason.empty()) return false;
        e.reason = fault_name(static_cast<FaultKind>(e.kind));
        return true;
      });
    default:
      return true;
  }
}

}  // namespace aa::fw
