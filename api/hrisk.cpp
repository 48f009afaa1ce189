#include "api/hrisk.hpp"

#include "checker/signature.hpp"
#include "lang/check.hpp"
#include "lang/parse.hpp"
#include "models/prism_explicit.hpp"
#include "models/storm_drn.hpp"
#include "properties/diagnostic.hpp"

namespace hrisk {

LoadedDtmc load_dtmc(const std::filesystem::path& path) {
  auto loaded = path.extension() == ".drn"
                    ? models::load_storm_drn(path)
                    : models::load_prism_explicit(models::sibling_paths(path));
  LoadedDtmc out;
  for (const auto& issue : loaded.issues)
    (issue.severity == Severity::error ? out.errors : out.warnings).push_back(headline(issue));
  out.diagnostics = std::move(loaded.issues);
  if (loaded.model) out.dtmc = std::make_shared<const Dtmc>(std::move(*loaded.model));
  return out;
}

PropertyList parse_properties(std::string_view text, const Dtmc& model,
                              const Environment* environment, std::string_view constants,
                              std::string_view file_name) {
  PropertyList out;
  properties::Source source{std::string(file_name), std::string(text)};
  // Errors, located, each with the notes that follow it.
  auto add = [&](const std::vector<Diagnostic>& diags, const Source& src) {
    bool in_error = false;
    for (const auto& d : diags) {
      if (d.severity == Severity::error) {
        out.diagnostics.push_back(locate(d, src));
        in_error = true;
      } else if (d.severity == Severity::note && in_error) {
        out.diagnostics.back().notes.push_back(locate(d, src));
      } else {
        in_error = false;
      }
    }
    out.errors.clear();
    for (const auto& d : out.diagnostics) out.errors.push_back(format(d));
  };
  auto parsed = lang::parse(text);
  add(parsed.diagnostics, source);
  if (!parsed.file) return out;
  std::vector<properties::Diagnostic> const_diags;
  auto overrides = lang::parse_const_overrides(constants, const_diags);
  if (!properties::has_errors(const_diags)) {
    // A value for a constant the file does not declare is a typo, not something to ignore.
    auto unknown = lang::check_const_names(*parsed.file, overrides, file_name);
    const_diags.insert(const_diags.end(), unknown.begin(), unknown.end());
  }
  add(const_diags, properties::Source{"--const", std::string(constants)});
  if (!out.errors.empty()) return out;
  auto checked =
      lang::check(*parsed.file, checker::signature_of(model, environment), overrides, text);
  add(checked.diagnostics, source);
  if (!out.errors.empty()) return out;
  for (auto& p : checked.properties)
    out.properties.push_back({p.name.value_or(""), p.text, p.expr, p.time_varying});
  return out;
}

Result check(const Dtmc& model, const Property& property, const Environment* environment,
             const CheckOptions& options) {
  if (!property.expr) {
    Result r;
    r.error = "empty property";
    return r;
  }
  return checker::check(model, *property.expr, environment, options);
}

std::string export_dtmc(const Dtmc& model, const std::filesystem::path& path) {
  std::optional<std::string> err;
  if (path.extension() == ".drn") {
    err = models::save_storm_drn(model, path);
  } else {
    auto stem = path.filename().string();
    err = models::save_prism_explicit(model, path.parent_path().empty() ? "." : path.parent_path(),
                                      stem);
  }
  return err.value_or("");
}

}  // namespace hrisk
