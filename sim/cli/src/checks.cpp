#include "aa/cli/checks.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "aa/sim/printable.hpp"
#include "aa/sim/scenario.hpp"

namespace aa::cli {
namespace {

std::string g(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace

CLI::Validator finite_range(double lo, double hi) {
  const std::string range = "[" + g(lo) + ", " + g(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0') return "'" + sim::echo(text) + "' is not a number";
        if (!std::isfinite(value)) return text + " is not a finite number";
        if (value < lo || value > hi) return g(value) + " is out of range " + range;
        return "";
      },
      "NUMBER in " + range, "finite_range");
}

CLI::Validator seed_range() {
  const std::string range = "[0, " + g(static_cast<double>(sim::kMaxSeed)) + "]";
  return CLI::Validator(
      [range](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.size() <= 16 && text.find_first_not_of("0123456789") == std::string::npos;
        if (!digits || std::strtoull(text.c_str(), nullptr, 10) > sim::kMaxSeed) {
          return "'" + sim::echo(text) + "' is not an integer in " + range;
        }
        return "";
      },
      "INTEGER in " + range, "seed_range");
}

void print_error(const char* program, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", program, sim::echo(message, 1000).c_str());
}

std::optional<int> parse(CLI::App& app, int argc, char** argv, const char* program) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help: the help text, exit 0
    print_error(program, e.what());
    return 2;
  }
  return std::nullopt;
}

}  // namespace aa::cli
