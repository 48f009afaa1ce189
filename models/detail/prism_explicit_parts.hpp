#pragma once

// The parts of the PRISM explicit reader (models/prism_explicit.cpp) that the distributed
// reader (distributed/import.cpp) shares: the `.lab` and `.sta` parsers, which return plain
// data for the whole model (the serial reader moves it into its DtmcBuilder, each rank of the
// distributed one keeps its own rows), the check of one `.tra` line, and the wording of the
// row problems, so that both engines report a file's errors in the same words.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "models/detail/text_input.hpp"
#include "models/dtmc.hpp"
#include "models/state_set.hpp"

namespace hrisk::models::detail {

/// The labels of a `.lab` file in declaration order, each with its states (n bits each).
using ParsedLabels = std::vector<std::pair<std::string, StateSet>>;

/// A `.lab` file's header: the labels in declaration order and the slot of each index.
struct LabHeader {
  std::vector<std::string> names;
  std::map<std::size_t, std::size_t> slot_of_index;  // label index in the file -> slot
  std::size_t line = 0;                              // the header's line number
  std::size_t body = 0;                              // the byte after the header line
};

/// Parses the header of a `.lab` file (its first line that is neither blank nor a comment)
/// for a model of `n` states whose labels take `bytes_per_label` each (refused beyond the
/// machine's memory). Reports the first error to `r`, then returns nothing.
std::optional<LabHeader> parse_lab_header(std::string_view text, std::size_t n,
                                          double bytes_per_label, Reporter& r);

/// Called for each line of a `.lab` body: the state and the slots of its labels.
using LabLineSink = std::function<void(std::size_t, const std::vector<std::size_t>&)>;

/// Parses whole lines of a `.lab` body (`text`, preceded in the file by `lines_before`
/// lines): each line's state and label indices, checked against `n` and the header. Reports
/// the first error to `r` (located by its line in the file), then returns false.
bool parse_lab_lines(std::string_view text, std::size_t lines_before, std::size_t n,
                     const LabHeader& header, Reporter& r, const LabLineSink& on_line);

/// What is wrong with a parsed `.lab` whose "init" label has `init_states` states: no
/// "init" declared, or none carrying it (reported at the header's line), else nothing.
std::optional<std::string> lab_init_problem(const LabHeader& header, std::uint64_t init_states);

/// Parses a `.lab` file for a model of `n` states: the header's labels and the states
/// listed for each. Reports the first error to `r` (then returns nothing), also a header
/// without "init" or an "init" no state carries.
std::optional<ParsedLabels> parse_lab(std::string_view text, std::size_t n, Reporter& r);

/// A `.sta` file's header: the variables' names in order.
struct StaHeader {
  std::vector<std::string> names;
  std::vector<std::size_t> columns;  // each name's 1-based column in the header line
  std::size_t line = 0;              // the header's line number
  std::size_t body = 0;              // the byte after the header line
};

/// Parses the header of a `.sta` file (its first line that is neither blank nor a comment).
/// Reports the first error to `r` (a name given twice at its line and column), then returns
/// nothing.
std::optional<StaHeader> parse_sta_header(std::string_view text, Reporter& r);

enum class StaKind { integer, real, boolean };

/// One `.sta` line `STATE:(VALUE,...)` parsed as far as it goes: the state (if its index
/// parsed and is below n), the values and kinds up to the first bad one, and the first
/// error. `error_order` places the error within the line among the checks that need the
/// other lines (a state listed twice: 0, after the state's own errors; a column's kinds
/// mixed at value v: sta_value_order(v) + 1): the file's first error is the least
/// (line, order).
struct StaLine {
  std::size_t state = 0;
  bool has_state = false;
  std::vector<double> values;
  std::vector<std::int64_t> integers;  // aligned with values: the exact integer, else 0
  std::vector<StaKind> kinds;
  std::optional<std::string> error;
  std::size_t error_order = 0;
};
StaLine parse_sta_line(std::string_view line, std::size_t n, const StaHeader& header);

/// The order within a line of the checks of value v (sta_value_order(v) + 1: its kind
/// against the column's).
inline std::size_t sta_value_order(std::size_t v) { return 2 + 2 * v; }

std::string sta_listed_twice_message(std::size_t state);
std::string sta_mixed_message(const std::string& variable);
std::string sta_missing_message(std::size_t listed, std::size_t n, std::size_t missing);

/// Parses a `.sta` file for a model of `n` states: the header's variables in order, each
/// with its kind and its value in every state (8 bytes a state). Reports the first error to
/// `r` (then returns nothing), also a state without values.
std::optional<std::vector<StateVariable>> parse_sta(std::string_view text, std::size_t n,
                                                    Reporter& r);

/// What is wrong with a `.tra` line: the message and the field at fault (a view into the
/// line; empty where the line ends too early or the whole line is at fault).
struct LineProblem {
  std::string message;
  std::string_view field;
};

/// Checks a `.tra` line as `SOURCE TARGET PROBABILITY [ACTION]` with both states below `n`
/// and the probability in [0, 1]: nothing if it is one (s, t and p then set), else the
/// first problem.
std::optional<LineProblem> check_transition(std::string_view line, std::size_t n, std::size_t& s,
                                            std::size_t& t, double& p);

/// The row problems of a `.tra` (DtmcBuilder::build's words): a duplicate transition
/// refused, a row sum off by more than the tolerance, a summed duplicate above 1.
std::string duplicate_transition_message(std::size_t source, std::size_t target);
std::string row_sum_message(std::size_t source, double sum, double tolerance);
std::string summed_transition_message(std::size_t source, std::size_t target, double p);

}  // namespace hrisk::models::detail
