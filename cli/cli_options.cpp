#include "cli/cli_options.hpp"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <optional>

#include <fmt/format.h>

#include "base/system_memory.hpp"

namespace hrisk::cli {

std::string format_number(double value) {
  if (std::isinf(value)) return value > 0 ? "Infinity" : "-Infinity";  // as PRISM prints it
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, ptr);
}

namespace {

/// The whole text as a double (strtod's syntax, as CLI11 converts it); nothing if it is not one.
std::optional<double> read_real(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

std::string interval_text(double lo, double hi, Ends ends) {
  const bool open_low = ends == Ends::open_low || ends == Ends::open;
  const bool open_high = ends == Ends::open_high || ends == Ends::open;
  return fmt::format("{}{:g}, {:g}{}", open_low ? '(' : '[', lo, hi, open_high ? ')' : ']');
}

bool inside(double v, double lo, double hi, Ends ends) {
  const bool open_low = ends == Ends::open_low || ends == Ends::open;
  const bool open_high = ends == Ends::open_high || ends == Ends::open;
  return (open_low ? v > lo : v >= lo) && (open_high ? v < hi : v <= hi);
}

}  // namespace

CLI::Validator real_in(double lo, double hi, Ends ends, std::string why) {
  const std::string range = interval_text(lo, hi, ends);
  if (!why.empty()) why = ": " + why;
  return CLI::Validator(
      [lo, hi, ends, range, why](std::string& text) -> std::string {
        const auto v = read_real(text);
        if (!v) return fmt::format("Value {} is not a number (expected one in {})", text, range);
        if (!std::isfinite(*v))
          return fmt::format("Value {} is not a finite number (expected one in {})", text, range);
        if (!inside(*v, lo, hi, ends))
          return fmt::format("Value {} not in range {}{}", text, range, why);
        return {};
      },
      "in " + range);
}

CLI::Validator positive_up_to(double hi) { return real_in(0, hi, Ends::open_low); }

CLI::Validator zero_or_real_in(double lo, double hi) {
  const std::string interval = interval_text(lo, hi, Ends::closed);
  const std::string range = "0 or " + interval;
  return CLI::Validator(
      [lo, hi, range, interval](std::string& text) -> std::string {
        const auto v = read_real(text);
        if (!v) return fmt::format("Value {} is not a number (expected {})", text, range);
        if (!std::isfinite(*v))
          return fmt::format("Value {} is not a finite number (expected {})", text, range);
        if (*v != 0 && !(*v >= lo && *v <= hi))
          return fmt::format("Value {} is neither 0 nor in {}", text, interval);
        return {};
      },
      range);
}

CLI::Validator integer_in(std::uint64_t lo, std::uint64_t hi, std::string why) {
  const std::string range = fmt::format("[{}, {}]", lo, hi);
  if (!why.empty()) why = ": " + why;
  return CLI::Validator(
      [lo, hi, range, why](std::string& text) -> std::string {
        // strtoull would read "-5" as 2^64 - 5: only digits (after an optional '+') convert.
        const std::size_t start = !text.empty() && text[0] == '+' ? 1 : 0;
        if (start < text.size() && std::isdigit(static_cast<unsigned char>(text[start]))) {
          errno = 0;
          char* end = nullptr;
          const unsigned long long v = std::strtoull(text.c_str() + start, &end, 0);
          if (end == text.c_str() + text.size()) {
            if (errno == ERANGE || v < lo || v > hi)
              return fmt::format("Value {} not in range {}{}", text, range, why);
            return {};
          }
        }
        // Not an integer: say "not in range" where it is a number outside it (-5, 1e30).
        const auto r = read_real(text);
        if (r && std::isfinite(*r) &&
            (*r < static_cast<double>(lo) || *r > static_cast<double>(hi)))
          return fmt::format("Value {} not in range {}{}", text, range, why);
        return fmt::format("Value {} is not an integer in {}", text, range);
      },
      "integer in " + range);
}

CLI::Validator seed() { return integer_in(0, std::numeric_limits<std::uint64_t>::max()); }

double available_memory() { return base::available_memory(); }

std::string bytes_text(double b) {
  if (b >= 1024.0 * 1024 * 1024) return fmt::format("{:.2f} GiB", b / (1024.0 * 1024 * 1024));
  if (b >= 1024.0 * 1024) return fmt::format("{:.1f} MiB", b / (1024.0 * 1024));
  return fmt::format("{:.0f} KiB", b / 1024.0);
}

}  // namespace hrisk::cli
