#pragma once

#include <string>

#include "properties/ast.hpp"

namespace hrisk::properties {

/// How a binary operator is written in the property language (`<=>`, `&`, `<=`, `+`, …).
const char* spelling(BinaryOp op);

/// Prints an expression in the property language, with the fewest parentheses that keep the
/// tree (parse(print(e)) == e, spans aside).
std::string print(const Expr& expr);

/// Prints a path formula (`F<=3 "bad"`, `"a" U[2,5] "b"`).
std::string print(const PathFormula& path);

/// Prints a whole file: constants, formulas, labels, reward structures, then properties, one
/// per line.
std::string print(const PropertyFile& file);

/// Structural equality, ignoring spans (used by round-trip tests).
bool same_tree(const Expr& a, const Expr& b);

/// Structural equality of path formulas, ignoring spans.
bool same_tree(const PathFormula& a, const PathFormula& b);

}  // namespace hrisk::properties
