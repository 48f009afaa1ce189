#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "properties/ast.hpp"
#include "properties/diagnostic.hpp"
#include "properties/signature.hpp"

namespace hrisk::lang {

/// One property after the semantic pass, ready for checker::check.
///
/// Invariants of `expr` (the checker relies on them):
///  - constants, `formula`s and labels defined in the file are substituted: the tree holds
///    only Literal, Identifier (kind variable or atom), LabelRef (labels of the model's
///    Signature, including "init" and "deadlock"), Unary, Binary, Call, ProbOp, RewardOp,
///    SteadyOp, Filter;
///  - time bounds, and the k of a RewardOp's `C<=k` and `I=k`, are integer Literals >= 0;
///    ProbOp and SteadyOp bounds are real Literals in [0,1]; RewardOp bounds are finite real
///    Literals >= 0;
///  - every RewardOp's `resolved` is non-null: either `model_index` (an index into
///    Signature::reward_structures, i.e. models::Dtmc::rewards()) with no items, or the items
///    of a `rewards` block of the file, whose guards (Boolean) and values (numeric, >= 0 when
///    constant) are substituted like any expression and hold no R or S operator; a RewardOp
///    with kind `reachability` has a Boolean `target`, the others a null one;
///  - it is well typed (R=? and S=? are real, R~r and S~p Boolean); a P or R nested in a P
///    (also through a label or formula) or in a reward item never ranges over a time-varying
///    atom, nor does a filter; R[F], R[S] and S never use one at all, neither in their target
///    or formula nor in their reward items (all rejected with a diagnostic). Time-varying
///    rewards therefore reach only C<=k and I=k, where the reward of step t is evaluated with
///    the atoms of step t.
struct CheckedProperty {
  std::optional<std::string> name;
  properties::Span span;
  std::string text;           // the property as written in the file
  properties::ExprPtr expr;   // resolved, see above
  bool time_varying = false;  // uses an atom of Signature::atoms (also through reward items)
};

/// A constant's value, given on the command line (`--const m=3,theta=0.05`).
struct ConstOverride {
  std::string name;
  std::string value;
  properties::Span name_span{};  // of `name` in the text given to parse_const_overrides
};

/// Parses `m=3,theta=0.05`. Diagnostics refer to the text itself (show it as "--const").
std::vector<ConstOverride> parse_const_overrides(std::string_view text,
                                                 std::vector<properties::Diagnostic>& diagnostics);

/// An error for each override that names no constant declared in `file`, at its name in the
/// --const text, with the nearest declared name suggested. `file_name`: the property file, as
/// the message names it.
std::vector<properties::Diagnostic> check_const_names(const properties::PropertyFile& file,
                                                      const std::vector<ConstOverride>& overrides,
                                                      std::string_view file_name);

struct CheckResult {
  std::vector<CheckedProperty> properties;  // empty if any error
  std::vector<properties::Diagnostic> diagnostics;
};

/// The semantic pass: resolves names against `signature`, evaluates constants (file order,
/// then `overrides` for those left undefined; an override of a defined constant is an
/// error), type-checks, validates bounds, and substitutes. `text` is the file's text (for
/// CheckedProperty::text).
CheckResult check(const properties::PropertyFile& file, const properties::Signature& signature,
                  const std::vector<ConstOverride>& overrides, std::string_view text);

}  // namespace hrisk::lang
