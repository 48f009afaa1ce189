#pragma once

// What the semantic pass (lang/check.cpp), constant evaluation (lang/constants.cpp) and the
// `--const` overrides (lang/const_overrides.cpp) share: a constant's value and its folding.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "properties/ast.hpp"

namespace hrisk::lang::detail {

/// The value of a constant expression (as properties::Literal holds it).
using Value = std::variant<bool, std::int64_t, double>;

inline bool numeric(properties::Type t) { return t != properties::Type::boolean; }

properties::Type type_of(const Value& v);
/// The value as a double (a Boolean as 0 or 1).
double as_double(const Value& v);
/// The value as the printer writes its literal.
std::string value_text(const Value& v);

/// `op` applied to the constant operand `v` (of the type the checker accepted).
Value fold_unary(properties::UnaryOp op, const Value& v);
/// `op` applied to the constant operands `a` and `b`: `type` is the result's type,
/// `lhs_type` that of `a`; nothing on integer overflow.
std::optional<Value> fold_binary(properties::BinaryOp op, properties::Type type,
                                 properties::Type lhs_type, const Value& a, const Value& b);
/// min, max or abs of the constant arguments `values` (at least one); `type` is the result's.
Value fold_call(properties::Function function, properties::Type type,
                const std::vector<Value>& values);

/// Parses a `--const` value: true, false, an integer (no '.', 'e' or 'E') or a double, all of
/// `text`; false if it is none of them.
bool parse_value(std::string_view text, Value& out);

}  // namespace hrisk::lang::detail
