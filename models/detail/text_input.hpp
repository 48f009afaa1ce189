#pragma once

// Shared machinery of the hand-written model file readers (PRISM explicit, Storm DRN).

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "base/mapped_file.hpp"
#include "models/prism_explicit.hpp"

namespace hrisk::models::detail {

/// Shows a token in a message: printable ASCII kept, the rest escaped, at most 24 chars.
std::string quote(std::string_view token);

/// A number in a message, round-trip exact (%.17g).
std::string fmt_double(double x);

/// A label or variable name: a letter or '_', then letters, digits and '_'.
bool is_identifier(std::string_view s);

/// Splits a buffer into lines, skipping blank lines and lines starting with `comment`.
class Lines {
 public:
  explicit Lines(std::string_view text, std::string_view comment = "#")
      : rest_(text), comment_(comment) {}
  /// Next line that is neither blank nor a comment; false at end of file.
  bool next(std::string_view& line);
  /// Number of lines consumed so far (the current line's number, 1-based).
  std::size_t number() const { return number_; }
  /// The text after the current line.
  std::string_view rest() const { return rest_; }

 private:
  std::string_view rest_;
  std::string_view comment_;
  std::size_t number_ = 0;
};

inline bool is_blank(char c) { return c == ' ' || c == '\t'; }

/// Next blank-separated field of `line`, advancing it; empty at end of line.
inline std::string_view field(std::string_view& line) {
  std::size_t i = 0;
  while (i < line.size() && is_blank(line[i])) ++i;
  std::size_t j = i;
  while (j < line.size() && !is_blank(line[j])) ++j;
  auto f = line.substr(i, j - i);
  line.remove_prefix(j);
  return f;
}

/// The whole token as a number (std::from_chars), or false.
template <typename T>
bool parse_number(std::string_view token, T& value) {
  if (token.empty()) return false;
  auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && ptr == token.data() + token.size();
}

/// What can start each model file (the first byte of a pipe is checked against it, so that
/// `cat /dev/urandom |` stops at its first block): blanks, line ends, `#` comments, and
/// digits (.tra, .lab, .srew, .trew), '(' (.sta), '@' or '/' (DRN).
bool can_start_numbers(char c);
bool can_start_sta(char c);
bool can_start_drn(char c);

/// The limits of a model file: a pipe may give at most `memory_limit` bytes (0: the
/// machine's physical memory), since a buffer beyond it could not hold the model either.
/// `found`: the file was found beside the model, not given (ExplicitPaths::found): a regular
/// file only.
base::ReadLimits model_read_limits(std::size_t memory_limit, bool (*can_start)(char),
                                   bool found = false);

/// Collects the issues of one file.
struct Reporter {
  std::string file;
  std::vector<FileIssue>& issues;
  bool failed = false;
  void error(std::size_t line, std::string message) {
    issues.push_back({.message = std::move(message), .file = file, .line = line});
    failed = true;
  }
  /// An error at a column of `source_line` (1-based, in code points), `length` underlined.
  void error_at(std::size_t line, std::size_t column, std::size_t length,
                std::string_view source_line, std::string message) {
    issues.push_back({.message = std::move(message),
                      .file = file,
                      .line = line,
                      .column = column,
                      .length = length,
                      .source_line = std::string(source_line)});
    failed = true;
  }
};

/// The message of the warning that `count` deadlocks were given self-loops, listing `first`
/// (the first five of them, in order).
std::string fixed_deadlocks_message(std::size_t count, const std::vector<std::size_t>& first);

/// The warning that `model`'s deadlocks were given self-loops (nothing if it has none).
void warn_fixed_deadlocks(const Dtmc& model, const std::string& file,
                          std::vector<FileIssue>& issues);

/// Builds the model, reporting build problems at the line of their row's first transition
/// (`row_lines[state]`, 0 if unknown) and fixed deadlocks as a warning; sets result.model.
void finish(DtmcBuilder&& builder, const BuildOptions& options, const std::string& file,
            const std::vector<std::uint32_t>& row_lines, LoadResult& result);

}  // namespace hrisk::models::detail
