// lang::parse: the driver of the grammar (lang/grammar.cpp). It runs the grammar one item at a
// time, so that it can report a syntax error and resume at the next `;`/line (error recovery
// stays in plain C++); a `rewards` block is driven one reward item at a time the same way.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "lang/detail/grammar.hpp"
#include "lang/detail/lexer.hpp"
#include "lang/parse.hpp"

namespace hrisk::lang {

namespace {

using namespace hrisk::properties;
using detail::Comment;
using detail::comment_at;
using detail::is_id_char;
using detail::It;
using detail::offset;
using detail::parse_item;
using detail::parse_reward_item;
using detail::parse_rewards_head;
using detail::skip_space;
using detail::State;
using detail::string_end;
using detail::SyntaxError;

/// Parsing stops after this many syntax errors.
constexpr std::size_t max_errors = 50;

// ---------------------------------------------------------------------------------------------
// The driver: items, separators, error positions and recovery

/// Where to resume after an error at `p`: after the next `;` or line end outside comments and
/// strings, or, in a `rewards` block, at an `endrewards` met before them.
It recover(It p, It end, bool in_rewards = false) {
  while (p < end) {
    const char c = *p;
    It stop = p;
    if (c == ';' || c == '\n') return p + 1;
    if (c == '"') {
      p = string_end(p, end);
    } else if (comment_at(p, end, stop) != Comment::none) {
      bool newline = false;
      p = skip_space(p, end, &newline);
      if (newline && p[-1] == '\n') return p;
    } else if (in_rewards && is_id_char(c)) {
      It q = p;
      while (q < end && is_id_char(*q)) ++q;
      if (std::string_view(p, static_cast<std::size_t>(q - p)) == "endrewards") return p;
      p = q;
    } else {
      ++p;
    }
  }
  return end;
}

/// Finds the first `/*` without its `*/` (outside strings and line comments).
It unterminated_comment(It p, It end) {
  while (p < end) {
    It stop = p;
    if (*p == '"') {
      p = string_end(p, end);
    } else if (const Comment c = comment_at(p, end, stop); c == Comment::unterminated) {
      return p;
    } else if (c != Comment::none) {
      p = stop;
    } else {
      ++p;
    }
  }
  return end;
}

/// An error is shown at the next token when it is on the same line, else right after the
/// previous one (so "expected ']'" at the end of a line points at the end of that line).
std::uint32_t error_offset(It base, It where, It end) {
  bool newline = false;
  const It next = skip_space(where, end, &newline);
  return static_cast<std::uint32_t>(((newline || next == end) ? where : next) - base);
}

Span error_span(It base, It where, It end) {
  const std::uint32_t at = error_offset(base, where, end);
  return Span{at, at};
}

/// Whether the keyword `word` starts at `p` (a whole word).
bool word_at(It p, It end, std::string_view word) {
  const auto left = static_cast<std::size_t>(end - p);
  return left >= word.size() && std::string_view(p, word.size()) == word &&
         (left == word.size() || !is_id_char(p[word.size()]));
}

std::size_t line_of(It base, It p) {
  return 1 + static_cast<std::size_t>(std::count(base, p, '\n'));
}

/// Parses a `rewards ... endrewards` block starting at `p` (at the keyword), one reward item at
/// a time, resuming after each bad item; returns where the next item starts.
It parse_rewards(State& st, It p, It end, std::vector<Diagnostic>& diags) {
  const It open = p;
  RewardDecl decl;
  st.rewards = &decl;
  st.nesting = 0;
  st.not_operators.clear();
  try {
    parse_rewards_head(st, p, end);
  } catch (const SyntaxError& e) {  // an unterminated name
    diags.push_back({Severity::error, error_span(st.base, e.where, end), e.message});
    p = recover(e.where, end);
  }
  for (;;) {
    const It before = p;
    p = skip_space(p, end);
    if (p == end || word_at(p, end, "const") || word_at(p, end, "label") ||
        word_at(p, end, "formula") || word_at(p, end, "rewards")) {
      diags.push_back({Severity::error, error_span(st.base, before, end),
                       "expected 'endrewards' to close the reward structure opened on line " +
                           std::to_string(line_of(st.base, open))});
      break;
    }
    if (word_at(p, end, "endrewards")) {
      p += std::string_view("endrewards").size();
      decl.span.end = offset(st, p);
      st.file->rewards.push_back(std::move(decl));
      break;
    }
    if (diags.size() >= max_errors) break;  // the caller says so
    const It item_begin = p;
    try {
      st.nesting = 0;
      st.not_operators.clear();
      if (!parse_reward_item(st, p, end)) {
        throw SyntaxError{item_begin, "expected a reward item 'guard : value;' or 'endrewards'"};
      }
    } catch (const SyntaxError& e) {
      diags.push_back({Severity::error, error_span(st.base, e.where, end), e.message});
      p = recover(std::max(e.where, item_begin), end, true);
    }
  }
  st.rewards = nullptr;
  return skip_space(p, end);
}

}  // namespace

ParseResult parse(std::string_view text) {
  ParseResult result;
  if (text.size() >= std::numeric_limits<std::uint32_t>::max()) {
    result.diagnostics.push_back(
        {Severity::error, Span{0, 0}, "property file too large (4 GiB or more)"});
    return result;
  }

  PropertyFile file;
  State st;
  st.base = text.data();
  st.file = &file;
  st.diags = &result.diagnostics;
  It end = text.data() + text.size();
  std::vector<Diagnostic>& diags = result.diagnostics;

  // An unterminated /* would swallow the rest of the file: report it, parse what comes before.
  if (It open = unterminated_comment(text.data(), end); open != end) {
    diags.push_back({Severity::error, Span{offset(st, open), offset(st, open) + 2},
                     "unterminated comment: '/*' without a matching '*/'"});
    end = open;
  }

  // A UTF-8 byte-order mark, as Windows editors write it: skipped, as compilers skip it (the
  // diagnostics' columns do not count it either).
  const bool bom = text.starts_with("\xEF\xBB\xBF");
  It p = skip_space(text.data() + (bom ? 3 : 0), end);
  while (p < end) {
    if (diags.size() >= max_errors) {
      diags.push_back(
          {Severity::note, error_span(st.base, p, end), "too many errors; stopping here"});
      break;
    }
    if (*p == ';') {  // an empty item
      p = skip_space(p + 1, end);
      continue;
    }
    if (word_at(p, end, "rewards")) {
      p = parse_rewards(st, p, end, diags);
      continue;
    }
    if (word_at(p, end, "endrewards")) {
      diags.push_back({Severity::error, Span{offset(st, p), offset(st, p) + 10},
                       "'endrewards' without a matching 'rewards'"});
      p = skip_space(p + 10, end);
      continue;
    }
    const It item_begin = p;
    try {
      st.nesting = 0;
      st.not_operators.clear();
      if (!parse_item(st, p, end)) {
        throw SyntaxError{item_begin,
                          "expected a property or a declaration ('const', 'label', "
                          "'formula', 'rewards')"};
      }
      bool newline = false;
      const It next = skip_space(p, end, &newline);
      if (next < end && *next == ';') {
        p = skip_space(next + 1, end);
      } else if (newline || next == end || p[-1] == ';') {
        p = next;
      } else {
        throw SyntaxError{p, "expected ';' or a new line after the property"};
      }
    } catch (const SyntaxError& e) {
      diags.push_back({Severity::error, error_span(st.base, e.where, end), e.message});
      p = skip_space(recover(std::max(e.where, item_begin), end), end);
    }
  }

  std::stable_sort(diags.begin(), diags.end(), [](const Diagnostic& a, const Diagnostic& b) {
    return a.span.begin < b.span.begin;
  });
  if (!has_errors(diags)) result.file = std::move(file);
  return result;
}

}  // namespace hrisk::lang
