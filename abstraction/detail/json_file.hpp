#pragma once
// Reading a JSON file against a schema, for the project's JSON files (motion-model.json, the
// calibration table): located schema errors (`$.pdfs[2].width: must be > 0`), the parse and the
// read as one Diagnostic, and the size-capped mapped read. Header-only; used from .cpp files.
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "base/mapped_file.hpp"
#include "diagnostics/diagnostic.hpp"

namespace hrisk::abstraction::detail {

/// A schema error at a JSON path (`$.bins[3].bound`).
struct SchemaError {
  std::string path;
  std::string message;
};

[[noreturn]] inline void fail(const std::string& path, std::string message) {
  throw SchemaError{path, std::move(message)};
}

/// The member `key` of the object `obj` at `path`.
inline const nlohmann::json& field(const nlohmann::json& obj, const std::string& path,
                                   const char* key) {
  if (!obj.is_object()) fail(path, "expected an object");
  auto it = obj.find(key);
  if (it == obj.end()) fail(path + "." + key, "missing field");
  return *it;
}

/// A finite number.
inline double number(const nlohmann::json& j, const std::string& path) {
  if (!j.is_number()) fail(path, fmt::format("expected a number, found {}", j.dump()));
  const double x = j.get<double>();
  if (!std::isfinite(x)) fail(path, "must be finite");
  return x;
}

/// What can start a JSON file: blanks, its object, or a UTF-8 byte-order mark.
inline bool can_start_json(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '{' || c == '\xef';
}

/// The outcome of reading one file: the value, or the error as data and as its headline.
template <class T>
struct JsonRead {
  std::optional<T> value;
  Diagnostic diagnostic;
  std::string error;  ///< headline(diagnostic); empty when read
};

/// Parses `text` (named `name` in messages) and reads it with `read(json) -> T`, which throws
/// SchemaError.
template <class T, class Read>
JsonRead<T> parse_json(const std::string& name, const std::string& text, Read read) {
  JsonRead<T> r;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e400
    r.diagnostic = Diagnostic{.message = fmt::format("not valid JSON: {}", e.what()), .file = name};
    r.error = headline(r.diagnostic);
    return r;
  }
  try {
    r.value = read(j);
  } catch (const SchemaError& e) {
    r.diagnostic = Diagnostic{.message = fmt::format("{}: {}", e.path, e.message), .file = name};
    r.error = headline(r.diagnostic);
  }
  return r;
}

/// Reads the file at `path` (at most `max_bytes`, refused at once if it cannot start a JSON
/// object) and parses it as parse_json does.
template <class T, class Read>
JsonRead<T> load_json(const std::string& path, std::size_t max_bytes, Read read) {
  base::MappedFile file;
  if (auto err = file.open(path, base::MappedFile::Access::sequential,
                           {.max_bytes = max_bytes, .can_start = &can_start_json})) {
    JsonRead<T> r;
    r.diagnostic = Diagnostic{
        .message = err->starts_with("cannot open") ? "cannot open the file" : *err, .file = path};
    r.error = headline(r.diagnostic);
    return r;
  }
  return parse_json<T>(path, std::string(file.text()), read);
}

}  // namespace hrisk::abstraction::detail
