#pragma once
// The firmware's LCM records, encoded from a table of each struct's fields
// (issue 13, flash): lcm-gen's C encoders spell out one call per field (1.9 KB
// for the six records the firmware sends); one loop over a table of 4-byte
// entries gives the same bytes. The wire format is LCM's: the type's 64-bit
// fingerprint (lcm-gen's __<type>_get_hash()), then each field in the
// .lcm file's order, integers big-endian, an array element by element, a
// string as int32 length (with its NUL) and its bytes with the NUL.
// tests/firmware/lcm_record_test.cpp checks every record against lcm-gen's
// encoder, byte for byte; the PIL comparison checks them again on the image.
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "aamsg_align_event_t.h"
#include "aamsg_align_status_t.h"
#include "aamsg_command_ack_t.h"
#include "aamsg_fault_event_t.h"
#include "aamsg_fault_status_t.h"
#include "aamsg_servo_status_t.h"

namespace aa::fw {

// One field of an lcm-gen C struct: its offset, its element's size in bytes
// (1, 2, 4 or 8; 0: a string, char*) and how many elements (1, or an array's).
struct LcmField {
  uint16_t offset;
  uint8_t size;
  uint8_t count;
};

template <typename Member>
constexpr LcmField lcm_field(std::size_t offset) {
  using Element = std::remove_all_extents_t<Member>;
  static_assert(std::is_integral_v<Element> || std::is_same_v<Element, char*>, "LCM integers and strings only");
  static_assert(sizeof(Member) / sizeof(Element) <= 255, "arrays up to 255 elements");
  return {static_cast<uint16_t>(offset), static_cast<uint8_t>(std::is_integral_v<Element> ? sizeof(Element) : 0),
          static_cast<uint8_t>(sizeof(Member) / sizeof(Element))};
}

// The fields of a record, in its .lcm order, and its fingerprint.
template <typename Message>
struct LcmRecord;

// The record's bytes into buf (at most maxlen), or -1 if they do not fit.
int lcm_encode(uint8_t* buf, int maxlen, int64_t fingerprint, const void* message, const LcmField* fields,
               std::size_t field_count);

template <typename Message>
int lcm_encode(uint8_t* buf, int maxlen, const Message& message) {
  return lcm_encode(buf, maxlen, LcmRecord<Message>::fingerprint(), &message, LcmRecord<Message>::kFields,
                    sizeof LcmRecord<Message>::kFields / sizeof(LcmField));
}

#define AA_LCM_FIELD(Struct, member) ::aa::fw::lcm_field<decltype(Struct::member)>(offsetof(Struct, member))

template <>
struct LcmRecord<aamsg_command_ack_t> {
  static int64_t fingerprint() { return __aamsg_command_ack_t_get_hash(); }
  static constexpr LcmField kFields[] = {
      AA_LCM_FIELD(aamsg_command_ack_t, utime),    AA_LCM_FIELD(aamsg_command_ack_t, seq),
      AA_LCM_FIELD(aamsg_command_ack_t, kind),     AA_LCM_FIELD(aamsg_command_ack_t, result),
      AA_LCM_FIELD(aamsg_command_ack_t, reason_code), AA_LCM_FIELD(aamsg_command_ack_t, reason),
      AA_LCM_FIELD(aamsg_command_ack_t, param_id),    AA_LCM_FIELD(aamsg_command_ack_t, param_value)};
};

template <>
struct LcmRecord<aamsg_align_event_t> {
  static int64_t fingerprint() { return __aamsg_align_event_t_get_hash(); }
  static constexpr LcmField kFields[] = {
      AA_LCM_FIELD(aamsg_align_event_t, utime),    AA_LCM_FIELD(aamsg_align_event_t, from_mode),
      AA_LCM_FIELD(aamsg_align_event_t, to_mode),  AA_LCM_FIELD(aamsg_align_event_t, rsl_cdbm),
      AA_LCM_FIELD(aamsg_align_event_t, q_mdeg),   AA_LCM_FIELD(aamsg_align_event_t, reason_code),
      AA_LCM_FIELD(aamsg_align_event_t, reason)};
};

template <>
struct LcmRecord<aamsg_fault_event_t> {
  static int64_t fingerprint() { return __aamsg_fault_event_t_get_hash(); }
  static constexpr LcmField kFields[] = {
      AA_LCM_FIELD(aamsg_fault_event_t, utime),  AA_LCM_FIELD(aamsg_fault_event_t, kind),
      AA_LCM_FIELD(aamsg_fault_event_t, raised), AA_LCM_FIELD(aamsg_fault_event_t, axis),
      AA_LCM_FIELD(aamsg_fault_event_t, detail), AA_LCM_FIELD(aamsg_fault_event_t, active_mask),
      AA_LCM_FIELD(aamsg_fault_event_t, reason)};
};

template <>
struct LcmRecord<aamsg_fault_status_t> {
  static int64_t fingerprint() { return __aamsg_fault_status_t_get_hash(); }
  static constexpr LcmField kFields[] = {
      AA_LCM_FIELD(aamsg_fault_status_t, utime),          AA_LCM_FIELD(aamsg_fault_status_t, active_mask),
      AA_LCM_FIELD(aamsg_fault_status_t, latched_mask),   AA_LCM_FIELD(aamsg_fault_status_t, brake_released),
      AA_LCM_FIELD(aamsg_fault_status_t, raised),         AA_LCM_FIELD(aamsg_fault_status_t, last_raised_ms),
      AA_LCM_FIELD(aamsg_fault_status_t, axis),           AA_LCM_FIELD(aamsg_fault_status_t, detail)};
};

template <>
struct LcmRecord<aamsg_align_status_t> {
  static int64_t fingerprint() { return __aamsg_align_status_t_get_hash(); }
  static constexpr LcmField kFields[] = {
      AA_LCM_FIELD(aamsg_align_status_t, utime),              AA_LCM_FIELD(aamsg_align_status_t, mode),
      AA_LCM_FIELD(aamsg_align_status_t, alarm),              AA_LCM_FIELD(aamsg_align_status_t, fade),
      AA_LCM_FIELD(aamsg_align_status_t, beyond_mount),       AA_LCM_FIELD(aamsg_align_status_t, reference_measured),
      AA_LCM_FIELD(aamsg_align_status_t, rsl_below_range),    AA_LCM_FIELD(aamsg_align_status_t, noise_cdb),
      AA_LCM_FIELD(aamsg_align_status_t, rsl_cdbm),           AA_LCM_FIELD(aamsg_align_status_t, rsl_expected_cdbm),
      AA_LCM_FIELD(aamsg_align_status_t, alarm_margin_cdb),   AA_LCM_FIELD(aamsg_align_status_t, best_rsl_cdbm),
      AA_LCM_FIELD(aamsg_align_status_t, best_q_mdeg),        AA_LCM_FIELD(aamsg_align_status_t, last_good_q_mdeg),
      AA_LCM_FIELD(aamsg_align_status_t, alignments),         AA_LCM_FIELD(aamsg_align_status_t, search_legs)};
};

template <>
struct LcmRecord<aamsg_servo_status_t> {
  static int64_t fingerprint() { return __aamsg_servo_status_t_get_hash(); }
  static constexpr LcmField kFields[] = {
      AA_LCM_FIELD(aamsg_servo_status_t, utime),             AA_LCM_FIELD(aamsg_servo_status_t, motion),
      AA_LCM_FIELD(aamsg_servo_status_t, relay_state),       AA_LCM_FIELD(aamsg_servo_status_t, relay_axis),
      AA_LCM_FIELD(aamsg_servo_status_t, relay_fault),       AA_LCM_FIELD(aamsg_servo_status_t, relay_switches),
      AA_LCM_FIELD(aamsg_servo_status_t, servo_state),       AA_LCM_FIELD(aamsg_servo_status_t, target_mdeg),
      AA_LCM_FIELD(aamsg_servo_status_t, reference_mdeg),    AA_LCM_FIELD(aamsg_servo_status_t, position_mdeg),
      AA_LCM_FIELD(aamsg_servo_status_t, error_mdeg),        AA_LCM_FIELD(aamsg_servo_status_t, rate_mdps),
      AA_LCM_FIELD(aamsg_servo_status_t, feed_forward_mv),   AA_LCM_FIELD(aamsg_servo_status_t, p_mv),
      AA_LCM_FIELD(aamsg_servo_status_t, i_mv),              AA_LCM_FIELD(aamsg_servo_status_t, output_mv),
      AA_LCM_FIELD(aamsg_servo_status_t, drive_mv),          AA_LCM_FIELD(aamsg_servo_status_t, tick_work_max_us),
      AA_LCM_FIELD(aamsg_servo_status_t, commands_rejected), AA_LCM_FIELD(aamsg_servo_status_t, commands_busy),
      AA_LCM_FIELD(aamsg_servo_status_t, commands_lost),     AA_LCM_FIELD(aamsg_servo_status_t, param_store)};
};

#undef AA_LCM_FIELD

}  // namespace aa::fw
