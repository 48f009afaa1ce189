#include "checker/signature.hpp"

namespace hrisk::checker {

properties::Signature signature_of(const models::Dtmc& model,
                                   const models::Environment* environment) {
  properties::Signature sig;
  for (const auto& v : model.variables()) {
    auto type = v.type == models::StateVariable::Type::boolean ? properties::Type::boolean
                : v.type == models::StateVariable::Type::real  ? properties::Type::real
                                                               : properties::Type::integer;
    sig.variables.push_back({v.name, type});
  }
  for (const auto& [name, set] : model.labels()) sig.labels.push_back(name);
  for (const auto& r : model.rewards()) sig.reward_structures.push_back(r.name);
  if (environment != nullptr)
    for (const auto& a : environment->atoms())
      sig.atoms.push_back({a.name, a.boolean ? properties::Type::boolean : properties::Type::real});
  return sig;
}

}  // namespace hrisk::checker
