#pragma once

#include <string>
#include <vector>

#include "properties/ast.hpp"

namespace hrisk::properties {

/// A named, typed thing a property may refer to.
struct Symbol {
  std::string name;
  Type type = Type::integer;
};

/// What the model (and its environment) offers to properties: state variables, labels, and
/// time-varying atoms such as `occupied`, `relspeed`, `dist`. Built by the caller (cli, façade)
/// from a models::Dtmc and a models::Environment, so that lang/ needs neither.
struct Signature {
  std::vector<Symbol> variables;
  std::vector<std::string> labels;
  std::vector<Symbol> atoms;
  /// The model's reward structures in order (names may be empty: PRISM's unnamed ones).
  std::vector<std::string> reward_structures;
};

}  // namespace hrisk::properties
