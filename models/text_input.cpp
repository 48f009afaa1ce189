#include "models/detail/text_input.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>

#include "base/system_memory.hpp"

namespace hrisk::models::detail {

std::string quote(std::string_view token) {
  std::string out = "'";
  std::size_t shown = 0;
  for (char c : token) {
    if (shown++ == 24) {
      out += "...";
      break;
    }
    auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    }
  }
  return out + "'";
}

std::string fmt_double(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

bool is_identifier(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

namespace {
bool is_space_or_comment(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '#';
}
}  // namespace

bool can_start_numbers(char c) {
  return is_space_or_comment(c) || static_cast<unsigned char>(c - '0') <= 9;
}

bool can_start_sta(char c) { return is_space_or_comment(c) || c == '('; }

bool can_start_drn(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '@' || c == '/';
}

base::ReadLimits model_read_limits(std::size_t memory_limit, bool (*can_start)(char), bool found) {
  return {.max_stream_bytes = memory_limit > 0 ? memory_limit : base::physical_memory(),
          .can_start = can_start,
          .regular_only = found};
}

bool Lines::next(std::string_view& line) {
  while (!rest_.empty()) {
    auto eol = rest_.find('\n');
    line = rest_.substr(0, eol);
    rest_ = eol == std::string_view::npos ? std::string_view{} : rest_.substr(eol + 1);
    ++number_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    auto first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos || line.substr(first).starts_with(comment_)) continue;
    return true;
  }
  return false;
}

std::string fixed_deadlocks_message(std::size_t count, const std::vector<std::size_t>& first) {
  std::string list;
  for (std::size_t i = 0; i < first.size() && i < 5; ++i) {
    if (i) list += ", ";
    list += std::to_string(first[i]);
  }
  if (count > 5) list += ", ...";
  return "deadlocks detected and fixed in " + std::to_string(count) +
         " states (self-loop added, labelled \"deadlock\"): " + list;
}

void warn_fixed_deadlocks(const Dtmc& model, const std::string& file,
                          std::vector<FileIssue>& issues) {
  const auto& dead = model.fixed_deadlocks();
  if (dead.empty()) return;
  issues.push_back({.severity = Severity::warning,
                    .message = fixed_deadlocks_message(dead.size(), dead),
                    .file = file});
}

void finish(DtmcBuilder&& builder, const BuildOptions& options, const std::string& file,
            const std::vector<std::uint32_t>& row_lines, LoadResult& result) {
  std::vector<BuildProblem> problems;
  auto model = std::move(builder).build(options, problems);
  for (const auto& p : problems) {
    std::size_t line = p.state && *p.state < row_lines.size() ? row_lines[*p.state] : 0;
    result.issues.push_back({.message = p.message, .file = file, .line = line, .state = p.state});
  }
  if (!model) return;
  warn_fixed_deadlocks(*model, file, result.issues);
  result.model = std::move(model);
}

}  // namespace hrisk::models::detail
