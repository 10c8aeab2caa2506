#pragma once
// Text from outside (file names, scenario values, arguments) made safe to put
// in a one-line message or a JSON string: whatever the bytes were, the result
// is valid UTF-8 without control characters.
#include <cstddef>
#include <string>
#include <string_view>

namespace aa::sim {

// Control characters and bytes that are not valid UTF-8 become \xNN;
// valid UTF-8 (ASCII included) is kept as it is.
std::string printable(std::string_view text);

// printable(), cut to max_bytes of the input: a longer text keeps its head,
// then "... (N bytes)", so that an echoed 50 MB value stays a short line.
std::string echo(std::string_view text, std::size_t max_bytes = 64);

}  // namespace aa::sim
