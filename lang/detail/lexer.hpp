#pragma once

// The one lexer of the property language's whitespace, comments and strings: the grammar's
// skipper (lang/detail/directives.hpp) and the driver's error recovery (lang/parse.cpp) both
// read comments and strings through it.

#include <cstddef>
#include <string_view>

namespace hrisk::lang::detail {

using It = const char*;

/// Whitespace between tokens: ' ', '\t', '\r', '\n', '\f', '\v'.
inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

inline bool is_id_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

enum class Comment { none, line, block, unterminated };

/// The comment that starts at `p`, if any, and where it stops (`stop`): a line comment `//` at
/// its '\n' (not consumed) or `end`, a block comment after its first "*/", an unterminated
/// `/*` at `end`.
inline Comment comment_at(It p, It end, It& stop) {
  if (end - p < 2 || p[0] != '/') return Comment::none;
  if (p[1] == '/') {
    stop = p;
    while (stop < end && *stop != '\n') ++stop;
    return Comment::line;
  }
  if (p[1] != '*') return Comment::none;
  const std::string_view rest(p + 2, static_cast<std::size_t>(end - p - 2));
  const std::size_t close = rest.find("*/");
  if (close == std::string_view::npos) {
    stop = end;
    return Comment::unterminated;
  }
  stop = p + 2 + close + 2;
  return Comment::block;
}

/// The end of the string that starts at `p` (at its '"'): after its closing '"', or, when the
/// line or the text ends first, there (a '\n' is not consumed).
inline It string_end(It p, It end) {
  ++p;
  while (p < end && *p != '"' && *p != '\n') ++p;
  if (p < end && *p == '"') ++p;
  return p;
}

/// Skips whitespace and comments (an unterminated one to `end`) from `p`; `newline` tells
/// whether a line ended on the way.
inline It skip_space(It p, It end, bool* newline = nullptr) {
  bool crossed = false;
  while (p < end) {
    It stop = p;
    if (*p == '\n') {
      crossed = true;
      ++p;
    } else if (is_space(*p)) {
      ++p;
    } else if (comment_at(p, end, stop) != Comment::none) {
      if (std::string_view(p, static_cast<std::size_t>(stop - p)).find('\n') !=
          std::string_view::npos) {
        crossed = true;
      }
      p = stop;
    } else {
      break;
    }
  }
  if (newline) *newline = crossed;
  return p;
}

}  // namespace hrisk::lang::detail
