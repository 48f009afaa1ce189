#include "models/detail/text_input.hpp"

#include <cstdio>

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

void warn_fixed_deadlocks(const Dtmc& model, const std::string& file,
                          std::vector<FileIssue>& issues) {
  const auto& dead = model.fixed_deadlocks();
  if (dead.empty()) return;
  std::string list;
  for (std::size_t i = 0; i < dead.size() && i < 5; ++i) {
    if (i) list += ", ";
    list += std::to_string(dead[i]);
  }
  if (dead.size() > 5) list += ", ...";
  issues.push_back({.severity = Severity::warning,
                    .message = "deadlocks detected and fixed in " + std::to_string(dead.size()) +
                               " states (self-loop added, labelled \"deadlock\"): " + list,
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
