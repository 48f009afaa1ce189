// Storm's explicit DRN format ("direct encoding"), as written by `storm --exportbuild
// model.drn` and read by Storm's DirectEncodingParser, restricted to DTMCs.
#include "models/storm_drn.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>

#include "models/detail/text_input.hpp"

namespace hrisk::models {

namespace {

using detail::field;
using detail::Lines;
using detail::parse_number;
using detail::quote;
using detail::Reporter;

std::string_view trim(std::string_view s) {
  while (!s.empty() && detail::is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && detail::is_blank(s.back())) s.remove_suffix(1);
  return s;
}

/// Drops leading `{...}` groups (observations, valuations) from `rest`.
void skip_braces(std::string_view& rest) {
  rest = trim(rest);
  while (!rest.empty() && rest.front() == '{') {
    auto end = rest.find('}');
    rest = end == std::string_view::npos ? std::string_view{} : trim(rest.substr(end + 1));
  }
}

/// The rewards of the reward models, per state (`state i [r1, r2]`) and per state's one
/// action (`action 0 [r1, r2]`, earned on every transition taken from the state).
struct DrnRewards {
  std::vector<std::string> names;  // from @reward_models
  std::size_t columns = 0;         // rewards per group, fixed by the names or the first group
  std::size_t columns_line = 0;    // where the first group fixed it
  std::vector<std::vector<double>> state, action;  // [model][state], empty while all zero
};

/// A leading `[r1, r2, ...]` group of `rest`, if any, into `rewards` at `state` (of `n`).
bool read_reward_group(std::string_view& rest, std::size_t ln, std::size_t state, std::size_t n,
                       bool action, DrnRewards& rewards, Reporter& r) {
  rest = trim(rest);
  if (rest.empty() || rest.front() != '[') return true;
  const auto close = rest.find(']');
  if (close == std::string_view::npos) {
    r.error(ln, "expected ']' to close the rewards " + quote(rest));
    return false;
  }
  auto list = rest.substr(1, close - 1);
  rest = trim(rest.substr(close + 1));
  std::vector<double> values;
  while (true) {
    const auto comma = list.find(',');
    const auto token = trim(list.substr(0, comma));
    double value = 0;
    if (!parse_number(token, value)) {
      r.error(ln, "expected a reward (a number), found " + quote(token));
      return false;
    }
    if (!std::isfinite(value) || value < 0) {
      r.error(ln, "reward " + std::string(token) +
                      (std::isfinite(value) ? " is negative (rewards must be >= 0)"
                                            : " is not a finite number"));
      return false;
    }
    values.push_back(value);
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
  if (rewards.columns == 0 && rewards.names.empty()) {
    rewards.columns = values.size();
    rewards.columns_line = ln;
    rewards.state.resize(values.size());
    rewards.action.resize(values.size());
  }
  if (values.size() != rewards.columns) {
    r.error(ln, "expected " + std::to_string(rewards.columns) + " rewards, " +
                    (rewards.names.empty() ? "as on line " + std::to_string(rewards.columns_line)
                                           : std::string("one per @reward_models name")) +
                    ", found " + std::to_string(values.size()));
    return false;
  }
  auto& table = action ? rewards.action : rewards.state;
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (values[k] == 0.0) continue;
    if (table[k].empty()) table[k].assign(n, 0.0);
    table[k][state] = values[k];
  }
  return true;
}

}  // namespace

// Could be split into the header sections (up to @model), the state/action/transition lines and the
// attachment of the reward structures; left whole because the first two read one `Lines` in file
// order, each check returning at its line, and all three share `rewards`.
LoadResult load_storm_drn(const std::filesystem::path& path, const BuildOptions& options) {
  LoadResult result;
  Reporter r{path.string(), result.issues};
  base::MappedFile file;
  if (auto err =
          file.open(path, base::MappedFile::Access::sequential,
                    detail::model_read_limits(options.memory_limit, &detail::can_start_drn))) {
    r.error(0, *err);
    return result;
  }
  Lines lines(file.text(), "//");
  std::string_view line;
  std::optional<std::size_t> n;
  std::size_t n_line = 0;
  bool model_section = false;
  // Header: @type, @parameters, @reward_models, @nr_states, @nr_choices, ... until @model.
  // Blank lines are skipped, so an empty section is followed directly by the next `@`.
  std::optional<std::string_view> pending;
  DrnRewards rewards;
  auto next_line = [&](std::string_view& l) {
    if (pending) {
      l = *pending;
      pending.reset();
      return true;
    }
    return lines.next(l);
  };
  while (next_line(line)) {
    line = trim(line);
    const std::size_t ln = lines.number();
    if (line.starts_with("@type:")) {
      auto type = trim(line.substr(6));
      if (type != "DTMC") {
        r.error(ln, "expected '@type: DTMC', found " + quote(type) + " (hrisk checks DTMCs)");
        return result;
      }
    } else if (line == "@parameters") {
      std::string_view value;
      if (!next_line(value)) break;
      value = trim(value);
      if (!value.starts_with("@")) {
        r.error(lines.number(),
                "parametric models are not supported, found parameters " + quote(value));
        return result;
      }
      pending = value;
    } else if (line == "@reward_models") {
      std::string_view value;
      if (!next_line(value)) break;
      value = trim(value);
      if (value.starts_with("@")) {
        pending = value;  // no reward models
        continue;
      }
      for (auto name = field(value); !name.empty(); name = field(value))
        rewards.names.emplace_back(name);
      rewards.columns = rewards.names.size();
      rewards.state.resize(rewards.columns);
      rewards.action.resize(rewards.columns);
    } else if (line == "@nr_states") {
      std::string_view count;
      std::size_t value = 0;
      if (!next_line(count) || !parse_number(trim(count), value) || value == 0) {
        r.error(lines.number(),
                "expected the number of states (a positive integer) after @nr_states");
        return result;
      }
      n = value;
      n_line = lines.number();
    } else if (line == "@model") {
      model_section = true;
      break;
    } else if (line.starts_with("@") && line != "@placeholders" && line != "@nr_choices") {
      r.error(ln, "unknown section " + quote(line) +
                      "; expected @type, @parameters, @reward_models, @nr_states, @nr_choices or "
                      "@model");
      return result;
    }
    // Other lines are the values of sections hrisk does not use (placeholders, the choice
    // count).
  }
  if (!model_section) {
    r.error(lines.number(), "the file ends before the @model section");
    return result;
  }
  if (!n) {
    r.error(lines.number(), "@nr_states must come before @model");
    return result;
  }
  // Each state has its own line `state i` (8 bytes at least): a count that the rest of the
  // file cannot hold is refused before anything is allocated for it.
  if (*n > lines.rest().size() / 8 + 1) {
    r.error(n_line, "@nr_states is " + std::to_string(*n) + ", but the " +
                        std::to_string(lines.rest().size()) +
                        " bytes after @model cannot list that many states (truncated file?)");
    return result;
  }
  DtmcBuilder builder(*n);
  std::vector<std::uint32_t> row_lines(*n, 0);
  std::vector<std::pair<std::string, StateSet>> labels;  // in order of first appearance
  std::optional<std::size_t> state;
  std::size_t expected_state = 0;
  bool in_action = false;
  while (lines.next(line)) {
    const std::size_t ln = lines.number();
    auto rest = trim(line);
    auto head = field(rest);
    if (head == "state") {
      std::size_t s = 0;
      auto id = field(rest);
      if (!parse_number(id, s)) {
        r.error(ln, "expected a state index after 'state', found " + quote(id));
        return result;
      }
      if (s != expected_state) {
        r.error(ln, s >= *n
                        ? "state index " + std::to_string(s) + " out of range: @nr_states is " +
                              std::to_string(*n)
                        : "expected state " + std::to_string(expected_state) + ", found state " +
                              std::to_string(s) + " (states must be listed in order)");
        return result;
      }
      if (s >= *n) {
        r.error(ln, "state index " + std::to_string(s) + " out of range: @nr_states is " +
                        std::to_string(*n));
        return result;
      }
      ++expected_state;
      state = s;
      in_action = false;
      row_lines[s] = static_cast<std::uint32_t>(ln);
      if (!read_reward_group(rest, ln, s, *n, false, rewards, r)) return result;
      skip_braces(rest);
      for (auto label = field(rest); !label.empty(); label = field(rest)) {
        if (label.size() >= 2 && label.front() == '"' && label.back() == '"')
          label = label.substr(1, label.size() - 2);
        auto it = std::find_if(labels.begin(), labels.end(),
                               [&](const auto& l) { return l.first == label; });
        if (it == labels.end())
          it = labels.emplace(labels.end(), std::string(label), StateSet(*n, false));
        it->second[s] = true;
      }
    } else if (head == "action") {
      if (!state) {
        r.error(ln, "'action' before the first 'state'");
        return result;
      }
      if (in_action) {
        r.error(ln, "state " + std::to_string(*state) +
                        " has a second action: a DTMC has one distribution per state");
        return result;
      }
      in_action = true;
      field(rest);  // the action's name
      if (!read_reward_group(rest, ln, *state, *n, true, rewards, r)) return result;
    } else {
      // `target : probability`
      std::size_t t = 0;
      double p = 0;
      auto colon = field(rest);
      auto prob = field(rest);
      if (!in_action) {
        r.error(ln, "expected 'state' or 'action', found " + quote(trim(line)));
        return result;
      }
      if (!parse_number(head, t) || colon != ":" || prob.empty() || !field(rest).empty()) {
        r.error(ln, "expected a transition 'TARGET : PROBABILITY', found " + quote(trim(line)));
        return result;
      }
      if (!parse_number(prob, p)) {
        r.error(ln, "expected a probability (a number in [0, 1]), found " + quote(prob));
        return result;
      }
      if (t >= *n) {
        r.error(ln, "state index " + std::to_string(t) + " out of range: @nr_states is " +
                        std::to_string(*n));
        return result;
      }
      if (!(p >= 0.0 && p <= 1.0)) {
        r.error(ln, "probability " + std::string(prob) + " is outside [0, 1]");
        return result;
      }
      builder.add_transition(*state, t, p);
    }
  }
  if (expected_state != *n) {
    r.error(lines.number(), "the file lists " + std::to_string(expected_state) +
                                " states, but @nr_states is " + std::to_string(*n) +
                                " (truncated file?)");
    return result;
  }
  if (std::none_of(labels.begin(), labels.end(), [](const auto& l) { return l.first == "init"; })) {
    r.error(0, "no state is labelled 'init': the model has no initial states");
    return result;
  }
  for (auto& [name, set] : labels) builder.set_label(name, std::move(set));
  detail::finish(std::move(builder), options, path.string(), row_lines, result);
  if (!result.model) return result;
  // An action's reward is earned on each transition it takes: a transition reward on every
  // entry of the state's row (its self-loop, for a fixed deadlock).
  const auto& P = result.model->transitions();
  for (std::size_t k = 0; k < rewards.columns; ++k) {
    RewardStructure structure;
    if (k < rewards.names.size()) structure.name = rewards.names[k];
    structure.state = std::move(rewards.state[k]);
    if (!rewards.action[k].empty()) {
      structure.transition.resize(static_cast<std::size_t>(P.nonZeros()));
      for (Eigen::Index i = 0; i < P.outerSize(); ++i)
        for (int j = P.outerIndexPtr()[i]; j < P.outerIndexPtr()[i + 1]; ++j)
          structure.transition[static_cast<std::size_t>(j)] =
              rewards.action[k][static_cast<std::size_t>(i)];
    }
    if (auto err = result.model->add_rewards(std::move(structure)); !err.empty()) {
      r.error(0, err);
      result.model.reset();
      return result;
    }
  }
  return result;
}

std::optional<std::string> save_storm_drn(const Dtmc& model, const std::filesystem::path& path) {
  const auto& structures = model.rewards();
  const auto& P = model.transitions();
  // DRN has one reward per state and action: a structure's transition rewards must be the
  // same on every transition out of a state.
  for (const auto& r : structures) {
    for (Eigen::Index i = 0; i < P.outerSize() && !r.transition.empty(); ++i) {
      const int b = P.outerIndexPtr()[i], e = P.outerIndexPtr()[i + 1];
      for (int k = b + 1; k < e; ++k)
        if (r.transition[static_cast<std::size_t>(k)] != r.transition[static_cast<std::size_t>(b)])
          return "cannot write " + path.string() + ": reward structure " +
                 (r.name.empty() ? std::string("(unnamed)") : "\"" + r.name + "\"") +
                 " gives the transitions out of state " + std::to_string(i) +
                 " different rewards; DRN has one reward per state and action";
    }
  }
  std::string out = "// Exported by hrisk\n@type: DTMC\n@parameters\n\n@reward_models\n";
  // Unnamed structures are named as Storm names them when names are missing (rew0, rew1, ...),
  // unless all are unnamed: then the line stays empty and they read back unnamed.
  const bool any_named = std::any_of(structures.begin(), structures.end(),
                                     [](const auto& r) { return !r.name.empty(); });
  for (std::size_t k = 0; k < structures.size() && any_named; ++k) {
    if (k) out += ' ';
    out += structures[k].name.empty() ? "rew" + std::to_string(k) : structures[k].name;
  }
  out += "\n@nr_states\n";
  out += std::to_string(model.num_states());
  out += "\n@nr_choices\n";
  out += std::to_string(model.num_states());
  out += "\n@model\n";
  const auto& labels = model.labels();
  char buf[32];
  auto append = [&](double x) {
    auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
    out.append(buf, ptr);
  };
  // ` [r1, r2, ...]`, Storm's layout, when the model has reward structures.
  auto group = [&](auto value) {
    if (structures.empty()) return;
    out += " [";
    for (std::size_t k = 0; k < structures.size(); ++k) {
      if (k) out += ", ";
      append(value(structures[k]));
    }
    out += ']';
  };
  for (Eigen::Index s = 0; s < P.outerSize(); ++s) {
    const auto state = static_cast<std::size_t>(s);
    out += "state ";
    out += std::to_string(s);
    group([&](const RewardStructure& r) { return r.state.empty() ? 0.0 : r.state[state]; });
    for (const auto& [name, set] : labels) {
      if (!set[state]) continue;
      out += ' ';
      out += name;
    }
    out += "\n\taction 0";
    const auto first = static_cast<std::size_t>(P.outerIndexPtr()[s]);
    group(
        [&](const RewardStructure& r) { return r.transition.empty() ? 0.0 : r.transition[first]; });
    out += '\n';
    for (TransitionMatrix::InnerIterator it(P, s); it; ++it) {
      out += "\t\t";
      out += std::to_string(it.col());
      out += " : ";
      append(it.value());
      out += '\n';
    }
  }
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return "cannot write " + path.string() + ": " + std::strerror(errno);
  f.write(out.data(), static_cast<std::streamsize>(out.size()));
  f.close();
  if (!f) return "cannot write " + path.string() + ": " + std::strerror(errno);
  return std::nullopt;
}

}  // namespace hrisk::models
