// PRISM's reward files, read against a finished model (transition rewards are aligned with
// its CSR non-zeros). See models/detail/prism_rewards.hpp for the format.
#include "models/detail/prism_rewards.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace hrisk::models::detail {

namespace {

enum class Kind { state, transition };

const char* kind_header(Kind kind) {
  return kind == Kind::state ? "# State rewards" : "# Transition rewards";
}

bool is_identifier(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

std::string_view trim_right(std::string_view s) {
  while (!s.empty() && (is_blank(s.back()) || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

/// The leading `#` lines: the structure's name, and the kind if the file says it.
bool read_comment_header(std::string_view text, Kind kind, Reporter& r, RewardFile& out) {
  constexpr std::string_view kName = "# Reward structure";
  std::size_t ln = 0;
  while (!text.empty() && text.front() == '#') {
    ++ln;
    const auto eol = text.find('\n');
    const auto line = trim_right(text.substr(0, eol));
    text = eol == std::string_view::npos ? std::string_view{} : text.substr(eol + 1);
    const Kind other = kind == Kind::state ? Kind::transition : Kind::state;
    if (line.starts_with(kind_header(other))) {
      r.error(ln, std::string("this is a ") + (other == Kind::state ? "state" : "transition") +
                      " rewards file (its header says '" + kind_header(other) + "'), expected " +
                      (kind == Kind::state ? "state" : "transition") + " rewards");
      return false;
    }
    if (!line.starts_with(kName)) continue;
    auto rest = line.substr(kName.size());
    if (out.name_line != 0) {
      r.error(ln, "a second '# Reward structure' line (the first is line " +
                      std::to_string(out.name_line) + ")");
      return false;
    }
    out.name_line = ln;
    if (rest.empty()) continue;  // an unnamed structure
    if (rest.size() >= 3 && rest[0] == ' ' && rest[1] == '"' && rest.back() == '"') {
      const auto name = rest.substr(2, rest.size() - 3);
      if (name.empty()) continue;
      if (is_identifier(name)) {
        out.name = std::string(name);
        continue;
      }
    }
    while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
    r.error(ln,
            "expected '# Reward structure \"NAME\"' (NAME an identifier) or "
            "'# Reward structure', found the name " +
                quote(rest));
    return false;
  }
  return true;
}

/// The reward's text as a number, finite and >= 0, or an error.
bool parse_reward(std::string_view token, std::size_t ln, Reporter& r, double& value) {
  if (!parse_number(token, value)) {
    r.error(ln, "expected a reward (a number), found " + quote(token));
    return false;
  }
  if (!std::isfinite(value)) {
    r.error(ln, "reward " + std::string(token) + " is not a finite number");
    return false;
  }
  if (value < 0) {
    r.error(ln,
            "reward " + std::string(token) + " is negative (PRISM refuses negative rewards too)");
    return false;
  }
  return true;
}

bool parse_index(std::string_view token, std::size_t ln, const char* what, std::size_t n,
                 Reporter& r, std::size_t& index) {
  if (!parse_number(token, index)) {
    r.error(ln,
            std::string("expected ") + what + " (a non-negative integer), found " + quote(token));
    return false;
  }
  if (index >= n) {
    r.error(ln, "state index " + std::to_string(index) + " out of range: the model has " +
                    std::to_string(n) + " states (0.." + std::to_string(n - 1) + ")");
    return false;
  }
  return true;
}

/// The line of the first entry before line `before` for which `same(line)` holds.
template <typename Same>
std::size_t first_line_where(std::string_view text, std::size_t before, Same same) {
  Lines lines(text);
  std::string_view line;
  lines.next(line);  // the header
  while (lines.next(line) && lines.number() < before)
    if (same(line)) return lines.number();
  return 0;
}

/// Both kinds: header, then entries of `fields` fields, each handed to `entry(fields, line)`.
template <typename Entry>
bool read_entries(std::string_view text, Kind kind, std::size_t n, Reporter& r, RewardFile& out,
                  Entry entry) {
  if (!read_comment_header(text, kind, r, out)) return false;
  Lines lines(text);
  std::string_view line;
  if (!lines.next(line)) {
    r.error(0, "the file is empty; expected a header line 'STATES ENTRIES'");
    return false;
  }
  const std::size_t header_line = lines.number();
  std::size_t states = 0, entries = 0;
  {
    auto rest = line;
    auto a = field(rest), b = field(rest), extra = field(rest);
    if (!parse_number(a, states) || !parse_number(b, entries) || !extra.empty()) {
      r.error(
          header_line,
          "expected a header 'STATES ENTRIES' (two non-negative integers), found " + quote(line));
      return false;
    }
  }
  if (states != n) {
    r.error(header_line, "the header declares " + std::to_string(states) +
                             " states, but the model has " + std::to_string(n));
    return false;
  }
  const std::size_t want = kind == Kind::state ? 2 : 3;
  std::size_t count = 0;
  std::string_view f[4];
  while (lines.next(line)) {
    const std::size_t ln = lines.number();
    if (count == entries) {
      r.error(ln, "more entries than the header (line " + std::to_string(header_line) +
                      ") declares: expected " + std::to_string(entries));
      return false;
    }
    auto rest = line;
    std::size_t got = 0;
    for (auto token = field(rest); !token.empty() && got < 4; token = field(rest)) f[got++] = token;
    if (got != want) {
      r.error(ln, std::string("expected '") +
                      (kind == Kind::state ? "STATE REWARD" : "SOURCE TARGET REWARD") + "' (" +
                      std::to_string(want) + " fields), found " + quote(line));
      return false;
    }
    if (!entry(f, ln, text)) return false;
    ++count;
  }
  if (count != entries) {
    r.error(lines.number(), "the file ends after " + std::to_string(count) +
                                " entries, but the header (line " + std::to_string(header_line) +
                                ") declares " + std::to_string(entries) + " (truncated file?)");
    return false;
  }
  return true;
}

}  // namespace

bool read_state_rewards(std::string_view text, std::size_t num_states, Reporter& r,
                        RewardFile& out) {
  out.values.assign(num_states, 0.0);
  std::vector<bool> seen(num_states, false);
  return read_entries(text, Kind::state, num_states, r, out,
                      [&](const std::string_view* f, std::size_t ln, std::string_view all) {
                        std::size_t s = 0;
                        double value = 0;
                        if (!parse_index(f[0], ln, "a state index", num_states, r, s) ||
                            !parse_reward(f[1], ln, r, value))
                          return false;
                        if (seen[s]) {
                          const auto first = first_line_where(all, ln, [&](std::string_view line) {
                            std::size_t t = 0;
                            return parse_number(field(line), t) && t == s;
                          });
                          r.error(ln, "state " + std::to_string(s) +
                                          " is listed twice (first at line " +
                                          std::to_string(first) + ")");
                          return false;
                        }
                        seen[s] = true;
                        out.values[s] = value;
                        return true;
                      });
}

bool read_transition_rewards(std::string_view text, const TransitionMatrix& transitions,
                             Reporter& r, RewardFile& out) {
  const auto n = static_cast<std::size_t>(transitions.rows());
  const auto nnz = static_cast<std::size_t>(transitions.nonZeros());
  const int* outer = transitions.outerIndexPtr();
  const int* inner = transitions.innerIndexPtr();
  out.values.assign(nnz, 0.0);
  std::vector<bool> seen(nnz, false);
  return read_entries(
      text, Kind::transition, n, r, out,
      [&](const std::string_view* f, std::size_t ln, std::string_view all) {
        std::size_t s = 0, t = 0;
        double value = 0;
        if (!parse_index(f[0], ln, "a source state index", n, r, s) ||
            !parse_index(f[1], ln, "a target state index", n, r, t) ||
            !parse_reward(f[2], ln, r, value))
          return false;
        const int* first = inner + outer[s];
        const int* last = inner + outer[s + 1];
        const int* at = std::lower_bound(first, last, static_cast<int>(t));
        if (at == last || *at != static_cast<int>(t)) {
          r.error(ln, "state " + std::to_string(s) + " has no transition to " + std::to_string(t) +
                          ": a transition reward needs a transition");
          return false;
        }
        const auto k = static_cast<std::size_t>(at - inner);
        if (seen[k]) {
          const auto first_at = first_line_where(all, ln, [&](std::string_view line) {
            std::size_t a = 0, b = 0;
            return parse_number(field(line), a) && parse_number(field(line), b) && a == s && b == t;
          });
          r.error(ln, "transition " + std::to_string(s) + " -> " + std::to_string(t) +
                          " is listed twice (first at line " + std::to_string(first_at) + ")");
          return false;
        }
        seen[k] = true;
        out.values[k] = value;
        return true;
      });
}

bool attach_reward_files(const std::vector<std::filesystem::path>& state_files,
                         const std::vector<std::filesystem::path>& transition_files, Dtmc& model,
                         std::vector<FileIssue>& issues,
                         const std::vector<std::filesystem::path>& found) {
  const std::size_t count = std::max(state_files.size(), transition_files.size());
  for (std::size_t i = 0; i < count; ++i) {
    RewardFile state, transition;
    for (Kind kind : {Kind::state, Kind::transition}) {
      const auto& files = kind == Kind::state ? state_files : transition_files;
      if (i >= files.size()) continue;
      Reporter r{files[i].string(), issues};
      base::MappedFile file;
      if (auto err = file.open(
              files[i], base::MappedFile::Access::sequential,
              model_read_limits(0, &can_start_numbers,
                                std::find(found.begin(), found.end(), files[i]) != found.end()))) {
        r.error(0, *err);
        return false;
      }
      const bool ok =
          kind == Kind::state
              ? read_state_rewards(file.text(), model.num_states(), r, state)
              : read_transition_rewards(file.text(), model.transitions(), r, transition);
      if (!ok) return false;
    }
    RewardStructure structure;
    if (i < state_files.size()) structure.name = state.name.value_or("");
    if (i < transition_files.size()) {
      const auto name = transition.name.value_or("");
      if (i < state_files.size() && name != structure.name) {
        auto show = [](const std::string& s) { return s.empty() ? "unnamed" : '"' + s + '"'; };
        issues.push_back(
            {.message = "reward structure " + std::to_string(i + 1) +
                        ": these transition rewards are " + show(name) +
                        ", but the state rewards they pair with (" + state_files[i].string() +
                        ") are " + show(structure.name) +
                        " (the i-th state and transition reward files form structure i)",
             .file = transition_files[i].string(),
             .line = transition.name_line});
        return false;
      }
      structure.name = name;
    }
    // All zero is as good as none, and costs nothing.
    auto all_zero = [](const std::vector<double>& v) {
      return std::all_of(v.begin(), v.end(), [](double x) { return x == 0.0; });
    };
    if (!all_zero(state.values)) structure.state = std::move(state.values);
    if (!all_zero(transition.values)) structure.transition = std::move(transition.values);
    if (auto err = model.add_rewards(std::move(structure)); !err.empty()) {
      const auto& file = i < state_files.size() ? state_files[i] : transition_files[i];
      issues.push_back({.message = err, .file = file.string()});
      return false;
    }
  }
  return true;
}

}  // namespace hrisk::models::detail
