#pragma once

#include "properties/signature.hpp"

namespace hrisk::lang::testing {

/// The signature the docs and the golden files are written against.
inline properties::Signature test_signature() {
  using properties::Type;
  properties::Signature s;
  s.variables = {{"x", Type::integer}, {"y", Type::integer}, {"speed", Type::real}};
  s.labels = {"bad", "goal", "init", "deadlock"};
  s.atoms = {{"occupied", Type::boolean}, {"relspeed", Type::real}, {"dist", Type::real}};
  s.reward_structures = {"time", ""};  // a named structure and an unnamed one (R{2})
  return s;
}

}  // namespace hrisk::lang::testing
