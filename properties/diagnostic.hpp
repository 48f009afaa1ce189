#pragma once
// The property language's diagnostics are the project's one diagnostic type
// (diagnostics/diagnostic.hpp), located by spans into the property text.

#include "diagnostics/diagnostic.hpp"
#include "properties/span.hpp"

namespace hrisk::properties {

using hrisk::Diagnostic;
using hrisk::format;
using hrisk::has_errors;
using hrisk::line_column;
using hrisk::LineColumn;
using hrisk::Severity;
using hrisk::Source;

}  // namespace hrisk::properties
