// The `--const` overrides: `m=3,theta=0.05` parsed into names and values, their names checked
// against the property file's constants, and the value text read (used by lang/check.cpp).

#include <algorithm>
#include <cctype>
#include <charconv>

#include "lang/check.hpp"
#include "lang/detail/constants.hpp"

namespace hrisk::lang {

using namespace hrisk::properties;

bool detail::parse_value(std::string_view text, Value& out) {
  if (text == "true") {
    out = true;
    return true;
  }
  if (text == "false") {
    out = false;
    return true;
  }
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (text.find_first_of(".eE") == std::string_view::npos) {
    std::int64_t i = 0;
    auto [p, ec] = std::from_chars(begin, end, i);
    if (ec == std::errc() && p == end) {
      out = i;
      return true;
    }
    return false;
  }
  double d = 0;
  auto [p, ec] = std::from_chars(begin, end, d);
  if (ec == std::errc() && p == end) {
    out = d;
    return true;
  }
  return false;
}

namespace {

bool is_name(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

}  // namespace

std::vector<ConstOverride> parse_const_overrides(std::string_view text,
                                                 std::vector<Diagnostic>& diagnostics) {
  std::vector<ConstOverride> out;
  auto trim = [&](std::size_t& b, std::size_t& e) {
    while (b < e && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1]))) --e;
  };
  const bool blank = std::all_of(
      text.begin(), text.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); });
  if (blank) return out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find(',', pos);
    if (end == std::string_view::npos) end = text.size();
    std::size_t b = pos;
    std::size_t e = end;
    trim(b, e);
    const Span item{static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(e)};
    if (b == e) {
      if (!blank) diagnostics.push_back({Severity::error, item, "expected NAME=VALUE"});
    } else if (const std::size_t eq = text.substr(b, e - b).find('=');
               eq == std::string_view::npos) {
      diagnostics.push_back({Severity::error, item, "expected NAME=VALUE, but there is no '='"});
    } else {
      std::size_t nb = b, ne = b + eq, vb = b + eq + 1, ve = e;
      trim(nb, ne);
      trim(vb, ve);
      const std::string name(text.substr(nb, ne - nb));
      const std::string value(text.substr(vb, ve - vb));
      if (!is_name(name)) {
        diagnostics.push_back({Severity::error,
                               Span{static_cast<std::uint32_t>(nb), static_cast<std::uint32_t>(ne)},
                               "expected a constant name before '='"});
      } else if (value.empty()) {
        diagnostics.push_back({Severity::error, item, "expected a value after '='"});
      } else if (std::any_of(out.begin(), out.end(),
                             [&](const ConstOverride& o) { return o.name == name; })) {
        diagnostics.push_back({Severity::error, item, "constant '" + name + "' is given twice"});
      } else {
        out.push_back(
            {name, value, Span{static_cast<std::uint32_t>(nb), static_cast<std::uint32_t>(ne)}});
      }
    }
    pos = end + 1;
  }
  return out;
}

std::vector<Diagnostic> check_const_names(const PropertyFile& file,
                                          const std::vector<ConstOverride>& overrides,
                                          std::string_view file_name) {
  std::vector<std::string> declared;
  for (const ConstDecl& c : file.constants) declared.push_back(c.name);
  std::vector<Diagnostic> out;
  for (const ConstOverride& o : overrides) {
    if (std::find(declared.begin(), declared.end(), o.name) != declared.end()) continue;
    std::string message = "no constant named '" + o.name + "' in " + std::string(file_name);
    if (auto s = hrisk::nearest_name(o.name, declared))
      message += "; did you mean '" + *s + "'?";
    else if (declared.empty())
      message += " (it declares no constants)";
    out.push_back({Severity::error, o.name_span, std::move(message)});
  }
  return out;
}

}  // namespace hrisk::lang
