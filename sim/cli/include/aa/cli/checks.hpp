#pragma once
// Option checks shared by aa-sim and aa-bench, so that both refuse the same
// way: a number must be finite and inside its range (CLI11's own Range and
// PositiveNumber let nan through), a seed is an integer 0 .. kMaxSeed, and any
// parse error is one line "program: message" on stderr with exit code 2.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace aa::cli {

// A finite number in [lo, hi]; the message prints the bounds as %g.
CLI::Validator finite_range(double lo, double hi);

// Digits only, at most aa::sim::kMaxSeed (no sign: "-1" is not 2^64 - 1).
CLI::Validator seed_range();

// Prints "program: message" to stderr: one line, echoed arguments cut.
void print_error(const char* program, const std::string& message);

// Parses argv. Returns the exit code when the program must stop now (0 after
// --help, 2 after a parse error, printed with print_error), nothing otherwise.
std::optional<int> parse(CLI::App& app, int argc, char** argv, const char* program);

}  // namespace aa::cli
