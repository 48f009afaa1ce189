// The property-file grammar's one translation unit (Boost.Spirit X3 is seen here only): the
// rules of lang/detail/grammar_def.hpp, run on one item at a time for the driver
// (lang/parse.cpp).

#include "lang/detail/grammar_def.hpp"

namespace hrisk::lang::detail {

bool parse_item(State& st, It& p, It end) {
  try {
    return x3::phrase_parse(p, end, x3::with<state_tag>(st)[item], skipper,
                            x3::skip_flag::dont_post_skip);
  } catch (const x3::expectation_failure<It>& e) {  // not thrown by this grammar; be safe
    throw SyntaxError{e.where(), "expected " + e.which()};
  }
}

void parse_rewards_head(State& st, It& p, It end) {
  x3::phrase_parse(p, end, x3::with<state_tag>(st)[rewards_head], skipper,
                   x3::skip_flag::dont_post_skip);
}

bool parse_reward_item(State& st, It& p, It end) {
  return x3::phrase_parse(p, end, x3::with<state_tag>(st)[reward_item], skipper,
                          x3::skip_flag::dont_post_skip);
}

}  // namespace hrisk::lang::detail
