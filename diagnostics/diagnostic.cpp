#include "diagnostics/diagnostic.hpp"

#include <algorithm>
#include <string>

namespace hrisk {

namespace {

constexpr std::string_view kBom = "\xEF\xBB\xBF";

/// What format() echoes of a source line, and how many notes it prints.
constexpr std::size_t kMaxEchoedCodePoints = 120;
constexpr std::size_t kMaxNotes = 10;

bool is_continuation(char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; }

std::string_view severity_word(Severity severity) {
  switch (severity) {
    case Severity::error: return "error";
    case Severity::warning: return "warning";
    case Severity::note: return "note";
  }
  return "error";
}

std::size_t code_points(std::string_view s) {
  return static_cast<std::size_t>(
      std::count_if(s.begin(), s.end(), [](char c) { return !is_continuation(c); }));
}

}  // namespace

LineColumn line_column(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  LineColumn lc;
  // A leading UTF-8 byte-order mark is not a column (the parsers skip it).
  const std::size_t start = text.starts_with(kBom) && offset >= kBom.size() ? kBom.size() : 0;
  for (std::size_t i = start; i < offset; ++i) {
    if (text[i] == '\n') {
      ++lc.line;
      lc.column = 1;
    } else if (!is_continuation(text[i])) {
      ++lc.column;
    }
  }
  return lc;
}

std::size_t code_point_column(std::string_view line, std::size_t byte_column) {
  if (byte_column == 0) return 0;
  return code_points(line.substr(0, std::min(byte_column - 1, line.size()))) + 1 +
         (byte_column - 1 > line.size() ? byte_column - 1 - line.size() : 0);
}

Diagnostic locate(Diagnostic d, const Source& source) {
  const std::string_view text = source.text;
  const std::size_t begin = std::min<std::size_t>(d.span.begin, text.size());
  const std::size_t end = std::clamp<std::size_t>(d.span.end, begin, text.size());
  const LineColumn lc = line_column(text, begin);
  std::size_t first = 0;
  if (begin > 0) {
    const std::size_t newline = text.rfind('\n', begin - 1);
    if (newline != std::string_view::npos) first = newline + 1;
  }
  std::size_t last = text.find('\n', begin);
  if (last == std::string_view::npos) last = text.size();
  std::string_view line = text.substr(first, last - first);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (first == 0 && line.starts_with(kBom)) {
    line.remove_prefix(kBom.size());
    first = kBom.size();
  }
  d.file = source.name;
  d.line = lc.line;
  d.column = lc.column;
  d.source_line = std::string(line);
  d.length = std::max<std::size_t>(
      1, code_points(text.substr(
             begin, std::min(end, first + line.size()) - std::min(begin, first + line.size()))));
  return d;
}

std::string headline(const Diagnostic& d) {
  std::string out = d.file;
  if (d.line > 0) {
    out += ':' + std::to_string(d.line);
    if (d.column > 0) out += ':' + std::to_string(d.column);
  }
  if (!out.empty()) out += ": ";
  out += severity_word(d.severity);
  out += ": ";
  out += d.message;
  if (!d.suggestion.empty()) out += "; did you mean '" + d.suggestion + "'?";
  return out;
}

namespace {

/// The byte offset of the code point `index` (0-based) of `s`, or s.size().
std::size_t byte_of(std::string_view s, std::size_t index) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (is_continuation(s[i])) continue;
    if (index-- == 0) return i;
  }
  return s.size();
}

/// The part of a long source line around `column` that a diagnostic echoes, with "…" where
/// it is cut, and the column within it: a 100,000-operand line would otherwise be echoed
/// whole, and padded as long again for the caret.
struct Window {
  std::string text;
  std::size_t column = 0;  // the caret's column in text
  bool cut_end = false;    // text ends with the "…" of a cut
};
Window shown_window(std::string_view line, std::size_t column) {
  const std::size_t total = code_points(line);
  if (total <= kMaxEchoedCodePoints) return {std::string(line), column, false};
  const std::size_t at = column > 0 ? std::min(column - 1, total) : 0;  // 0-based code point
  const std::size_t from = at > kMaxEchoedCodePoints / 3 ? at - kMaxEchoedCodePoints / 3 : 0;
  const std::size_t to = std::min(total, from + kMaxEchoedCodePoints);
  const std::size_t b = byte_of(line, from), e = byte_of(line, to);
  std::string shown = (from > 0 ? "\u2026" : "") + std::string(line.substr(b, e - b)) +
                      (to < total ? "\u2026" : "");
  return {std::move(shown), column > 0 ? column - from + (from > 0 ? 1 : 0) : 0, to < total};
}

}  // namespace

std::string format(const Diagnostic& d) {
  std::string out = headline(d) + '\n';
  // The caret under the column, padded per code point (tabs kept, whatever the tab width).
  if (d.line > 0 && (d.column > 0 || !d.source_line.empty())) {
    const auto [line, at, cut_end] = shown_window(d.source_line, d.column);
    out += "  " + line + "\n  ";
    std::size_t column = 1;
    for (std::size_t i = 0; i < line.size() && column < at; ++i) {
      if (is_continuation(line[i])) continue;
      out += line[i] == '\t' ? '\t' : ' ';
      ++column;
    }
    out += '^';
    const std::size_t cut = cut_end ? 1 : 0;
    const std::size_t rest = code_points(line) >= at + cut ? code_points(line) - at - cut
                                                           : 0;  // after the caret's, shown
    out.append(std::min(d.length > 0 ? d.length - 1 : 0, rest), '~');
    out += '\n';
  }
  const std::size_t notes = std::min(d.notes.size(), kMaxNotes);
  for (std::size_t k = 0; k < notes; ++k) out += format(d.notes[k]);
  if (d.notes.size() > notes)
    out += "note: " + std::to_string(d.notes.size() - notes) + " more notes not shown\n";
  return out;
}

std::string format(const Diagnostic& diagnostic, const Source& source) {
  return format(locate(diagnostic, source));
}

std::string format(const std::vector<Diagnostic>& diagnostics, const Source& source) {
  std::string out;
  for (const Diagnostic& d : diagnostics) out += format(d, source);
  return out;
}

std::string format(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const Diagnostic& d : diagnostics) out += format(d);
  return out;
}

bool has_errors(const std::vector<Diagnostic>& diagnostics) {
  return std::any_of(diagnostics.begin(), diagnostics.end(),
                     [](const Diagnostic& d) { return d.severity == Severity::error; });
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t subst = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, subst});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::optional<std::string> nearest_name(std::string_view name,
                                        const std::vector<std::string>& known) {
  const std::size_t limit = name.size() <= 2 ? 1 : name.size() <= 5 ? 2 : name.size() / 3;
  std::optional<std::string> best;
  std::size_t best_distance = limit + 1;
  for (const std::string& k : known) {
    const std::size_t d = edit_distance(name, k);
    if (d < best_distance && d < std::max(name.size(), k.size())) {
      best_distance = d;
      best = k;
    }
  }
  return best;
}

}  // namespace hrisk
