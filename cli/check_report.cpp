#include "cli/check_report.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "cli/cli_options.hpp"
#include "lang/parse.hpp"
#include "properties/diagnostic.hpp"

namespace hrisk::cli {

std::optional<std::string> read_property_file(const std::string& path, std::string& error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    error = path + ": error: is a directory, expected a property file";
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = path + ": error: cannot open the property file";
    return std::nullopt;
  }
  // Read in blocks up to a size no property file comes near, so that /dev/zero or a pipe
  // that never ends is an error rather than a process that eats the machine's memory.
  constexpr std::size_t kMaxBytes = 64u << 20;
  std::string text;
  char block[1 << 16];
  while (in.read(block, sizeof block) || in.gcount() > 0) {
    text.append(block, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxBytes) {
      error = path + ": error: the property file is longer than 64 MiB; is it the right file?";
      return std::nullopt;
    }
  }
  return text;
}

std::optional<PropertyInput> parse_property_input(std::string_view text, const std::string& path,
                                                  const std::string& constants, std::ostream* err) {
  auto parsed = lang::parse(text);
  if (properties::has_errors(parsed.diagnostics) || !parsed.file) {
    if (err) *err << properties::format(parsed.diagnostics, {path, std::string(text)});
    return std::nullopt;
  }
  std::vector<properties::Diagnostic> const_diags;
  auto overrides = lang::parse_const_overrides(constants, const_diags);
  if (!properties::has_errors(const_diags)) {
    auto unknown = lang::check_const_names(*parsed.file, overrides, path);
    const_diags.insert(const_diags.end(), unknown.begin(), unknown.end());
  }
  if (properties::has_errors(const_diags)) {
    if (err) *err << properties::format(const_diags, properties::Source{"--const", constants});
    return std::nullopt;
  }
  return PropertyInput{std::move(*parsed.file), std::move(overrides)};
}

std::optional<SelectedProperties> select_properties(const PropertyInput& input,
                                                    std::string_view text, const std::string& path,
                                                    const properties::Signature& signature,
                                                    const std::string& prop, std::ostream* err) {
  SelectedProperties s{lang::check(input.file, signature, input.overrides, text), {}};
  if (err && !s.checked.diagnostics.empty())
    *err << properties::format(s.checked.diagnostics, {path, std::string(text)});
  if (properties::has_errors(s.checked.diagnostics)) return std::nullopt;
  for (std::size_t i = 0; i < s.checked.properties.size(); ++i) {
    const auto& p = s.checked.properties[i];
    if (prop.empty() || (p.name && *p.name == prop) || prop == std::to_string(i + 1))
      s.selected.push_back(i);
  }
  if (s.selected.empty()) {
    if (err)
      *err << path << ": error: "
           << (prop.empty()
                   ? "the file has no property to check"
                   : "no property named '" + prop + "' (nor with that index: the file has " +
                         std::to_string(s.checked.properties.size()) + ")")
           << "\n";
    return std::nullopt;
  }
  return s;
}

std::string result_text(const CheckedResult& c) {
  const auto& r = c.result;
  if (!r.error.empty()) return "error: " + r.error;
  std::string main;
  if (r.boolean) {
    main = r.value != 0 ? "true" : "false";
  } else if (r.range) {
    main = "[" + format_number(r.range->first) + ", " + format_number(r.range->second) +
           "] (range over " + "the initial states)";
  } else {
    main = format_number(r.value);
  }
  std::string detail = r.method;
  if (r.probability) {
    if (r.stopped_early && r.range)
      detail = fmt::format("probability in [{}, {}]; {}, decided early after {} steps",
                           format_number(r.range->first), format_number(r.range->second), r.method,
                           r.steps);
    else if (r.method == "bounded-forward")
      detail = fmt::format("probability {}; {}, {} steps", format_number(*r.probability), r.method,
                           r.steps);
    else
      detail = fmt::format("probability {}; {}", format_number(*r.probability), r.method);
  } else if (r.iterations > 0) {
    detail += fmt::format(", {} iteration{}", r.iterations, r.iterations == 1 ? "" : "s");
  }
  if (r.error_bound)
    detail += *r.error_bound > 0 ? fmt::format(", certified error <= {:.2g}", *r.error_bound)
                                 : std::string(", certified exact up to rounding");
  // Where rows that sum to 1 only within the tolerance make up most of the bound, say so: the
  // remedy is the model's, not --epsilon.
  if (r.error_bound && r.row_sum_error > 0 && 2 * r.row_sum_error >= *r.error_bound)
    detail += fmt::format(
        ", of which {:.2g} from rows summing to 1 only within {:.2g} times the expected steps to "
        "leave",
        r.row_sum_error, r.row_defect);
  if (r.verdict_unproved)
    detail +=
        "; the bound lies within the certified error of the value: the verdict is not "
        "proved";
  return fmt::format("{} ({}, {:.3f} ms)", main, detail, c.milliseconds);
}

nlohmann::ordered_json result_json(const CheckedResult& c) {
  const auto& r = c.result;
  nlohmann::ordered_json j;
  j["index"] = c.index;
  if (c.property->name) j["name"] = *c.property->name;
  j["property"] = c.property->text;
  if (!r.error.empty()) {
    j["error"] = r.error;
    return j;
  }
  if (r.boolean) {
    j["value"] = r.value != 0;
  } else if (std::isinf(r.value)) {
    j["value"] = format_number(r.value);  // JSON has no infinity: "Infinity", as PRISM prints
  } else {
    j["value"] = r.value;
  }
  if (r.range) j["range"] = {r.range->first, r.range->second};
  if (r.probability) j["probability"] = *r.probability;
  j["method"] = r.method;
  j["iterations"] = r.iterations;
  if (r.error_bound) j["error_bound"] = *r.error_bound;
  if (r.error_bound && r.row_sum_error > 0) j["row_sum_error"] = r.row_sum_error;
  if (r.verdict_unproved) j["verdict_unproved"] = true;
  if (r.method == "bounded-forward") {
    j["steps"] = r.steps;
    j["stopped_early"] = r.stopped_early;
  }
  if (!r.printed.empty()) {
    auto& p = j["printed"] = nlohmann::ordered_json::array();
    for (auto [s, v] : r.printed) p.push_back({{"state", s}, {"value", v}});
  }
  j["time_ms"] = c.milliseconds;
  return j;
}

nlohmann::ordered_json report_json(const ModelSummary& model, const std::string& properties_file,
                                   const std::vector<CheckedResult>& results) {
  nlohmann::ordered_json doc;
  doc["model"] = {{"file", model.file},
                  {"states", model.states},
                  {"transitions", model.transitions},
                  {"initial_states", model.initial_states}};
  doc["properties_file"] = properties_file;
  auto& list = doc["results"] = nlohmann::ordered_json::array();
  for (const auto& c : results) list.push_back(result_json(c));
  return doc;
}

void print_report(std::ostream& out, const ModelSummary& model,
                  const std::vector<CheckedResult>& results) {
  out << fmt::format("Model: {} ({} states, {} transitions, {} initial state{}{})\n", model.file,
                     model.states, model.transitions, model.initial_states,
                     model.initial_states == 1 ? "" : "s", model.note);
  for (const auto& c : results) {
    out << "\nModel checking: " << c.property->text << "\n";
    out << (c.result.error.empty() ? "Result: " : "") << result_text(c) << "\n";
    for (auto [s, v] : c.result.printed) out << "  " << s << ": " << format_number(v) << "\n";
  }
}

}  // namespace hrisk::cli
