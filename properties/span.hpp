#pragma once

#include "diagnostics/diagnostic.hpp"

namespace hrisk::properties {

/// A half-open byte range [begin, end) into the source text of a property file.
using Span = hrisk::Span;

}  // namespace hrisk::properties
