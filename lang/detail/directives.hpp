#pragma once

// The custom Boost.Spirit X3 parsers the grammar needs (lang/detail/grammar_def.hpp): the
// skipper, `expect`, `nest`, `token`, `there` and `once`. Included by lang/grammar.cpp only.

#include <boost/spirit/home/x3.hpp>
#include <cstdint>
#include <string>

#include "lang/detail/grammar.hpp"

namespace hrisk::lang::detail {

namespace {

namespace x3 = boost::spirit::x3;
using namespace hrisk::properties;

using Range = boost::iterator_range<It>;

/// Deepest nesting of parentheses, P operators, filters and calls.
constexpr int max_nesting = 100;
/// Deepest expression tree (long operator chains make deep trees too).
constexpr std::uint32_t max_tree_depth = 2000;

struct state_tag;

Span span_of(const State& st, const Range& r) {
  return {offset(st, r.begin()), offset(st, r.end())};
}

// The skipper: one whitespace character or one comment (lang/detail/lexer.hpp) a call; an
// unterminated `/*` is not skipped (parse() reports it and stops before it).
struct space_parser : x3::parser<space_parser> {
  using attribute_type = x3::unused_type;
  static bool const has_attribute = false;

  template <typename Iterator, typename Context, typename RContext, typename Attribute>
  bool parse(Iterator& first, Iterator const& last, Context const&, RContext&, Attribute&) const {
    if (first == last) return false;
    if (is_space(*first)) {
      ++first;
      return true;
    }
    It stop = first;
    const Comment c = comment_at(first, last, stop);
    if (c != Comment::line && c != Comment::block) return false;
    first = stop;
    return true;
  }
};
constexpr space_parser skipper{};

// `quoted(what)`: a string (lang/detail/lexer.hpp), no skipping; one whose line or text ends
// before its closing '"' is a SyntaxError "expected <what>" there.
struct quoted_parser : x3::parser<quoted_parser> {
  using attribute_type = x3::unused_type;
  static bool const has_attribute = false;
  constexpr explicit quoted_parser(const char* what_) : what(what_) {}

  template <typename Iterator, typename Context, typename RContext, typename Attribute>
  bool parse(Iterator& first, Iterator const& last, Context const&, RContext&, Attribute&) const {
    if (first == last || *first != '"') return false;
    const It stop = string_end(first, last);
    if (stop - first < 2 || stop[-1] != '"')
      throw SyntaxError{stop, std::string("expected ") + what};
    first = stop;
    return true;
  }
  const char* what;
};

constexpr quoted_parser quoted(const char* what) { return quoted_parser(what); }

// `expect(what, p)`: p or a SyntaxError "expected <what>" at the current position.
template <typename Subject>
struct expect_directive : x3::unary_parser<Subject, expect_directive<Subject>> {
  using base_type = x3::unary_parser<Subject, expect_directive<Subject>>;
  static bool const is_pass_through_unary = true;
  constexpr expect_directive(Subject const& subject_, const char* what_)
      : base_type(subject_), what(what_) {}

  template <typename Iterator, typename Context, typename RContext, typename Attribute>
  bool parse(Iterator& first, Iterator const& last, Context const& context, RContext& rcontext,
             Attribute& attr) const {
    // X3 primitives skip whitespace even when they then fail; report where we stood before.
    const Iterator save = first;
    if (this->subject.parse(first, last, context, rcontext, attr)) return true;
    throw SyntaxError{save, std::string("expected ") + what};
  }
  const char* what;
};

template <typename P>
constexpr auto expect(const char* what, P const& p) {
  using Subject = typename x3::extension::as_parser<P>::value_type;
  return expect_directive<Subject>(x3::as_parser(p), what);
}

// `nest[p]`: counts nesting so that 10,000 parentheses give an error, not a stack overflow.
template <typename Subject>
struct nest_directive : x3::unary_parser<Subject, nest_directive<Subject>> {
  using base_type = x3::unary_parser<Subject, nest_directive<Subject>>;
  static bool const is_pass_through_unary = true;
  constexpr nest_directive(Subject const& subject_) : base_type(subject_) {}

  template <typename Iterator, typename Context, typename RContext, typename Attribute>
  bool parse(Iterator& first, Iterator const& last, Context const& context, RContext& rcontext,
             Attribute& attr) const {
    State& st = x3::get<state_tag>(context);
    if (st.nesting >= max_nesting) {
      throw SyntaxError{first, "expression nested too deeply (more than " +
                                   std::to_string(max_nesting) + " levels)"};
    }
    ++st.nesting;
    const bool ok = this->subject.parse(first, last, context, rcontext, attr);
    --st.nesting;
    return ok;
  }
};

struct nest_gen {
  template <typename P>
  constexpr auto operator[](P const& p) const {
    using Subject = typename x3::extension::as_parser<P>::value_type;
    return nest_directive<Subject>(x3::as_parser(p));
  }
};
constexpr nest_gen nest{};

// `token[p]`: the source range p matched, after skipping (X3's raw[] yields a placeholder
// attribute inside sequences; this one is always an iterator range).
template <typename Subject>
struct token_directive : x3::unary_parser<Subject, token_directive<Subject>> {
  using base_type = x3::unary_parser<Subject, token_directive<Subject>>;
  using attribute_type = Range;
  static bool const has_attribute = true;
  constexpr token_directive(Subject const& subject_) : base_type(subject_) {}

  template <typename Iterator, typename Context, typename RContext, typename Attribute>
  bool parse(Iterator& first, Iterator const& last, Context const& context, RContext& rcontext,
             Attribute& attr) const {
    const Iterator save = first;
    x3::skip_over(first, last, context);
    Iterator i = first;
    if (!this->subject.parse(i, last, context, rcontext, x3::unused)) {
      first = save;
      return false;
    }
    x3::traits::move_to(Range(first, i), attr);
    first = i;
    return true;
  }
};

struct token_gen {
  template <typename P>
  constexpr auto operator[](P const& p) const {
    using Subject = typename x3::extension::as_parser<P>::value_type;
    return token_directive<Subject>(x3::as_parser(p));
  }
};
constexpr token_gen token{};

// `there`: the byte offset where the previous token ended (no skipping).
struct there_parser : x3::parser<there_parser> {
  using attribute_type = std::uint32_t;
  static bool const has_attribute = true;

  template <typename Iterator, typename Context, typename RContext, typename Attribute>
  bool parse(Iterator& first, Iterator const&, Context const& context, RContext&,
             Attribute& attr) const {
    x3::traits::move_to(offset(x3::get<state_tag>(context), first), attr);
    return true;
  }
};
constexpr there_parser there{};

// `once<id>[p]`: p, unless p already failed at this position (after skipping) in this item.
template <typename Subject, int Id>
struct once_directive : x3::unary_parser<Subject, once_directive<Subject, Id>> {
  using base_type = x3::unary_parser<Subject, once_directive<Subject, Id>>;
  static bool const is_pass_through_unary = true;
  constexpr once_directive(Subject const& subject_) : base_type(subject_) {}

  template <typename Iterator, typename Context, typename RContext, typename Attribute>
  bool parse(Iterator& first, Iterator const& last, Context const& context, RContext& rcontext,
             Attribute& attr) const {
    State& st = x3::get<state_tag>(context);
    Iterator at = first;
    x3::skip_over(at, last, context);
    if (st.not_operators.count({at, Id})) return false;
    if (this->subject.parse(first, last, context, rcontext, attr)) return true;
    st.not_operators.insert({at, Id});
    return false;
  }
};

template <int Id>
struct once_gen {
  template <typename P>
  constexpr auto operator[](P const& p) const {
    using Subject = typename x3::extension::as_parser<P>::value_type;
    return once_directive<Subject, Id>(x3::as_parser(p));
  }
};
template <int Id>
constexpr once_gen<Id> once{};

}  // namespace

}  // namespace hrisk::lang::detail
