#pragma once
// Host side of the reason codes (aa/fw/reasons.hpp): their texts, and the
// records' `string reason` filled from them. Host builds only (aa_ground_text):
// the texts never reach the image, which sends the codes and leaves the
// strings empty (issue 13, flash). The host boards (hal/sim's telemetry port,
// which the PIL link delivers into too, and the test fakes) fill every record
// before anyone reads it, so what an operator sees is the text, as before.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "aa/fw/config_error.hpp"
#include "aa/fw/params.hpp"
#include "aa/fw/reasons.hpp"

// In aa::fw beside the types they describe (found by argument-dependent
// lookup as the firmware's own functions would be), but outside firmware/:
// std::string and std::vector have no place in an image's sources.
namespace aa::fw {

// The text of a code; "" for a code beyond its list (a newer image).
const char* reason_text(AlignReason r);
const char* reason_text(AckReason r);
const char* reason_text(ConfigPart p);
const char* reason_text(ConfigField f);
const char* reason_text(ConfigWhy w);

// How many codes each list has (docs, tests).
std::size_t align_reason_count();
std::size_t ack_reason_count();
std::size_t config_part_count();
std::size_t config_field_count();
std::size_t config_why_count();

// "part.field" of a refused configuration ("align.beamwidth_mdeg").
std::string config_key(const ConfigError& e);

// The parameter whose key is part.field ("servo[0].kp_mv_per_deg"); false when none is.
bool find_param(const char* part, const char* field, ParamId& out);
// A parameter's key, part.field.
std::string param_key(ParamId id);

// A telemetry frame as the firmware sent it (channel, LCM bytes): an
// align_event_t or command_ack_t with its reason_code and an empty reason
// gets the code's text, a fault_event_t the name of its kind; every other
// frame, and one already filled, stays as it is. false if the frame does
// not decode as its channel's type (left as it is).
bool fill_reason_text(uint8_t channel, std::vector<uint8_t>& bytes);

}  // namespace aa::fw
