#pragma once

// What the grammar (lang/grammar.cpp, the only translation unit that sees Boost.Spirit X3) and
// its driver (lang/parse.cpp) share: the parse state, the syntax error, and one entry point a
// kind of item.

#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "lang/detail/lexer.hpp"
#include "properties/ast.hpp"
#include "properties/diagnostic.hpp"

namespace hrisk::lang::detail {

struct State {
  It base = nullptr;
  int nesting = 0;
  properties::PropertyFile* file = nullptr;
  std::vector<properties::Diagnostic>* diags = nullptr;  // for errors that do not stop the parse
  properties::RewardDecl* rewards = nullptr;             // the `rewards` block being parsed
  std::set<std::pair<It, int>> not_operators;            // where `once<id>[p]` failed, in this item
};

/// A syntax error; `message` is complete ("expected ']' …"). `where` is where parsing stood
/// when it failed (before any whitespace).
struct SyntaxError {
  It where;
  std::string message;
};

inline std::uint32_t offset(const State& st, It p) {
  return static_cast<std::uint32_t>(p - st.base);
}

/// One item at `p` (a declaration or a property, added to st.file), `p` moved past it (no
/// whitespace skipped after it): false if none starts there. Throws SyntaxError (also for
/// an X3 expectation failure, "expected <what>").
bool parse_item(State& st, It& p, It end);
/// The head `rewards ["name"]` of a reward structure at `p` (starts *st.rewards). Throws
/// SyntaxError.
void parse_rewards_head(State& st, It& p, It end);
/// One reward item `guard : value;` at `p` (added to *st.rewards): false if none starts
/// there. Throws SyntaxError.
bool parse_reward_item(State& st, It& p, It end);

}  // namespace hrisk::lang::detail
