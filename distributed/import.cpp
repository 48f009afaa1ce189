// Distributed import of PRISM explicit files (docs/distributed.md). Each rank maps the whole
// `.tra` but reads only its byte range: the body is cut into equal byte ranges, each cut
// moved forward to a line start and then past the lines that continue the previous line's
// row, so that every rank holds whole rows. The ranks agree on ownership from their first
// sources (one all-gather), count each row's entries inside and outside their own column
// block in a first pass (which also checks every line, every row's sum and duplicates), and
// fill a MATMPIAIJ preallocated exactly in a second pass. Line numbers come from a prefix sum
// of the ranges' newline counts. Messages are the serial reader's (models/prism_explicit.cpp),
// whose line check, row-problem wording and `.lab`/`.sta` parsers this reader calls
// (models/detail/prism_explicit_parts.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

#include "base/mapped_file.hpp"
#include "distributed/model.hpp"
#include "models/detail/prism_explicit_parts.hpp"
#include "models/detail/text_input.hpp"

namespace hrisk::distributed {

const LocalLabel* Model::find_label(const std::string& name) const {
  for (const auto& l : labels)
    if (l.name == name) return &l;
  return nullptr;
}

const LocalVariable* Model::find_variable(const std::string& name) const {
  for (const auto& v : variables)
    if (v.name == name) return &v;
  return nullptr;
}

namespace {

using base::MappedFile;
using models::detail::field;
using models::detail::parse_number;
using models::detail::quote;

/// Opens `path` as the serial reader does, mapped (every rank maps it; only the pages a rank
/// reads are ever loaded); refuses what is not a regular file, which the ranks could not all
/// read. On failure returns the message.
std::optional<std::string> open_file(MappedFile& file, const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_directory(status) &&
      !std::filesystem::is_regular_file(status))
    return "cannot read: not a regular file (the distributed reader needs to seek)";
  return file.open(path);
}

/// Blank, or a `#` comment (after blanks).
bool skipped(std::string_view line) {
  const auto first = line.find_first_not_of(" \t");
  return first == std::string_view::npos || line[first] == '#';
}

/// The line starting at `at` (without its '\n' and a '\r' before it), and where the next
/// one starts.
std::string_view line_at(std::string_view text, std::size_t at, std::size_t& next) {
  const auto eol = text.find('\n', at);
  next = eol == std::string_view::npos ? text.size() : eol + 1;
  auto line = text.substr(at, (eol == std::string_view::npos ? text.size() : eol) - at);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

Diagnostic error_at(const std::string& file, std::size_t line, std::string message,
                    std::string_view source_line = {}, std::size_t byte_column = 0,
                    std::size_t length = 0) {
  Diagnostic d{.message = std::move(message), .file = file, .line = line};
  if (byte_column > 0) {
    d.source_line = std::string(source_line);
    d.column = code_point_column(source_line, byte_column);
    d.length = length;
  }
  return d;
}

/// The 1-based byte column of `token` (a view into `line`).
std::size_t column_of(std::string_view line, std::string_view token) {
  return static_cast<std::size_t>(token.data() - line.data()) + 1;
}

struct Header {
  std::uint64_t n = 0, m = 0;
  std::size_t line = 0;  // the header's line number
  std::size_t body = 0;  // byte offset of the line after it
};

std::optional<Diagnostic> read_header(std::string_view text, const std::string& file, Header& h) {
  std::size_t at = 0, number = 0;
  while (at < text.size()) {
    std::size_t next;
    auto line = line_at(text, at, next);
    ++number;
    at = next;
    if (skipped(line)) continue;
    h.line = number;
    h.body = next;
    const auto header = line;
    auto a = field(line), b = field(line), extra = field(line);
    if (!parse_number(a, h.n) || !parse_number(b, h.m) || !extra.empty())
      return error_at(file, h.line,
                      "expected a header 'STATES TRANSITIONS' (two non-negative integers), found " +
                          quote(header));
    if (h.n == 0)
      return error_at(file, h.line, "the header declares 0 states; a DTMC needs at least one");
    const auto limit = static_cast<std::uint64_t>(std::numeric_limits<PetscInt>::max());
    if (h.n > limit || h.m > limit)
      return error_at(file, h.line,
                      "the header declares more than 2^31-1 states or transitions (this PETSc is "
                      "built with 32-bit indices)");
    return std::nullopt;
  }
  return error_at(file, 0, "the file is empty; expected a header line 'STATES TRANSITIONS'");
}

/// The source of a transition line (its first field), if it is a number.
std::optional<std::uint64_t> source_of(std::string_view line) {
  std::uint64_t s;
  if (!parse_number(field(line), s)) return std::nullopt;
  return s;
}

/// Where the rank whose nominal cut is `cut` starts: the first line start at or after it,
/// moved past the lines that continue the row of the transition line before it. A line
/// whose source does not parse ends a row (its rank reports it).
std::size_t row_start(std::string_view text, std::size_t body, std::size_t cut) {
  if (cut <= body) return body;
  std::size_t x = cut;
  if (text[x - 1] != '\n') {
    const auto eol = text.find('\n', x);
    x = eol == std::string_view::npos ? text.size() : eol + 1;
  }
  if (x >= text.size()) return text.size();
  // The source of the last transition line before x.
  std::optional<std::uint64_t> previous;
  for (std::size_t end = x; end > body;) {
    const std::size_t start = [&] {
      if (end - 1 == body) return body;
      const auto nl = text.rfind('\n', end - 2);
      return nl == std::string_view::npos || nl < body ? body : nl + 1;
    }();
    std::size_t next;
    auto line = line_at(text, start, next);
    end = start;
    if (skipped(line)) continue;
    previous = source_of(line);
    break;
  }
  if (!previous) return x;
  while (x < text.size()) {
    std::size_t next;
    auto line = line_at(text, x, next);
    if (!skipped(line)) {
      auto s = source_of(line);
      if (!s || *s != *previous) return x;
    }
    x = next;
  }
  return text.size();
}

/// One transition line, checked as the serial reader checks it.
struct Transition {
  std::size_t s = 0, t = 0;
  double p = 0;
};

/// The serial reader's check of a line, located at the field at fault where there is one.
std::optional<Diagnostic> parse_transition(std::string_view line, std::size_t ln,
                                           const std::string& file, std::uint64_t n,
                                           Transition& tr) {
  auto problem = models::detail::check_transition(line, n, tr.s, tr.t, tr.p);
  if (!problem) return std::nullopt;
  const auto& f = problem->field;
  return error_at(file, ln, std::move(problem->message), line, f.empty() ? 0 : column_of(line, f),
                  f.size());
}

/// A rank's byte range of the body and what it knows of its neighbours.
struct Range {
  std::size_t begin = 0, end = 0;
  std::size_t first_line = 0;  // the file's line number of the range's first line
  PetscInt own_first = 0, own_last = 0;
};

/// A row being collected: its source, the line of its first transition, its entries.
struct Row {
  std::uint64_t source = 0;
  std::size_t line = 0;
  std::vector<std::pair<PetscInt, double>> entries;
};

/// Sorts a row by target and merges duplicates (summing them); returns the problems of the
/// serial reader's row check (duplicates refused, sum, summed entries above 1).
void finish_row(Row& row, const LoadOptions& options, std::vector<std::string>* problems) {
  auto& e = row.entries;
  std::stable_sort(e.begin(), e.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  const auto i = static_cast<std::size_t>(row.source);
  double sum = 0;
  std::size_t out = 0;
  bool duplicate_reported = false;
  for (std::size_t k = 0; k < e.size(); ++k) {
    sum += e[k].second;
    if (out > 0 && e[out - 1].first == e[k].first) {
      if (!options.sum_duplicates && problems != nullptr && !duplicate_reported) {
        problems->push_back(
            models::detail::duplicate_transition_message(i, static_cast<std::size_t>(e[k].first)));
        duplicate_reported = true;
      }
      e[out - 1].second += e[k].second;
    } else {
      e[out++] = e[k];
    }
  }
  e.resize(out);
  if (problems == nullptr) return;
  if (std::abs(sum - 1.0) > options.row_sum_tolerance)
    problems->push_back(models::detail::row_sum_message(i, sum, options.row_sum_tolerance));
  if (options.sum_duplicates)
    for (const auto& [j, p] : e)
      if (p > 1.0 + options.row_sum_tolerance)
        problems->push_back(
            models::detail::summed_transition_message(i, static_cast<std::size_t>(j), p));
}

/// What the first pass over a range found.
struct FirstPass {
  std::uint64_t transitions = 0;         // lines read before the first error
  std::optional<Diagnostic> error;       // the range's first bad line
  std::vector<Diagnostic> row_problems;  // at most 5, in file order
  bool any = false;                      // a transition was read
  std::uint64_t first_source = 0, last_source = 0;
  std::size_t first_line = 0;  // the line of the first transition
  std::string first_text;
  std::vector<PetscInt> diagonal, off_diagonal;  // entries per owned row
  std::vector<PetscInt> deadlocks;               // owned rows without transitions
  std::size_t lines = 0;                         // lines in the range
};

/// Calls `on_line(line, ln)` for every line of the range that is neither blank nor a comment,
/// in order, with its line number, until it returns false. Returns the last line's number.
template <typename OnLine>
std::size_t for_each_line(std::string_view text, const Range& r, OnLine&& on_line) {
  std::size_t ln = r.first_line - 1;
  for (std::size_t at = r.begin; at < r.end;) {
    std::size_t next;
    auto line = line_at(text, at, next);
    at = next;
    ++ln;
    if (!skipped(line) && !on_line(line, ln)) break;
  }
  return ln;
}

/// Calls `row(Row&)` for every row of the range in order, after `transition(tr, ln, line)`
/// accepted each of its lines (false: stop). Returns the lines read.
template <typename OnTransition, typename OnRow>
std::size_t scan(std::string_view text, const Range& r, const std::string& file, std::uint64_t n,
                 std::optional<Diagnostic>& error, OnTransition&& transition, OnRow&& on_row) {
  Row row;
  bool open = false;
  const auto last = for_each_line(text, r, [&](std::string_view line, std::size_t ln) {
    Transition tr;
    if (auto e = parse_transition(line, ln, file, n, tr)) {
      error = std::move(e);
      return false;
    }
    if (!transition(tr, ln, line)) return false;
    if (open && tr.s != row.source) {
      on_row(row);
      open = false;
    }
    if (!open) {
      row.source = tr.s;
      row.line = ln;
      row.entries.clear();
      open = true;
    }
    row.entries.emplace_back(static_cast<PetscInt>(tr.t), tr.p);
    return true;
  });
  if (open && !error) on_row(row);
  return last + 1 - r.first_line;
}

FirstPass first_pass(std::string_view text, const Range& r, const std::string& file,
                     std::uint64_t n, const LoadOptions& options) {
  FirstPass out;
  const auto local = static_cast<std::size_t>(r.own_last - r.own_first);
  out.diagonal.assign(local, 0);
  out.off_diagonal.assign(local, 0);
  std::vector<char> seen(local, 0);
  std::uint64_t previous = 0;
  bool overrun = false;  // a source beyond the owned rows: an order error, reported elsewhere
  std::vector<std::string> problems;
  out.lines = scan(
      text, r, file, n, out.error,
      [&](const Transition& tr, std::size_t ln, std::string_view line) {
        if (out.any && tr.s < previous) {
          out.error = error_at(file, ln,
                               "transitions out of order: state " + std::to_string(tr.s) +
                                   " after state " + std::to_string(previous) +
                                   "; the distributed reader needs them sorted by source state, "
                                   "as PRISM writes them (hrisk export writes them so)",
                               line, 1, std::to_string(tr.s).size());
          return false;
        }
        if (!out.any) {
          out.any = true;
          out.first_source = tr.s;
          out.first_line = ln;
          out.first_text = std::string(line);
        }
        previous = out.last_source = tr.s;
        ++out.transitions;
        return true;
      },
      [&](Row& row) {
        problems.clear();
        finish_row(row, options, out.row_problems.size() < 5 ? &problems : nullptr);
        for (auto& p : problems)
          if (out.row_problems.size() < 5)
            out.row_problems.push_back(error_at(file, row.line, std::move(p)));
        if (row.source < static_cast<std::uint64_t>(r.own_first) ||
            row.source >= static_cast<std::uint64_t>(r.own_last)) {
          overrun = true;
          return;
        }
        const auto i = static_cast<std::size_t>(row.source) - static_cast<std::size_t>(r.own_first);
        seen[i] = 1;
        for (const auto& [j, p] : row.entries)
          ++(j >= r.own_first && j < r.own_last ? out.diagonal[i] : out.off_diagonal[i]);
      });
  for (std::size_t i = 0; i < local && !overrun; ++i)
    if (!seen[i]) {
      out.deadlocks.push_back(r.own_first + static_cast<PetscInt>(i));
      out.diagonal[i] = 1;  // PRISM's self-loop
    }
  return out;
}

/// The line number and text of the k-th (0-based) transition line of the range.
std::pair<std::size_t, std::string> nth_transition(std::string_view text, const Range& r,
                                                   std::uint64_t k) {
  std::pair<std::size_t, std::string> out;
  out.first = for_each_line(text, r, [&](std::string_view line, std::size_t) {
    if (k-- > 0) return true;
    out.second = std::string(line);
    return false;
  });
  return out;
}

std::size_t count_newlines(std::string_view text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

/// The first error of all ranks (the lowest rank's: ranges are in file order) on rank 0,
/// with true on every rank if there is one.
bool report_first(const std::optional<Diagnostic>& local, std::vector<Diagnostic>& issues,
                  MPI_Comm comm) {
  std::vector<Diagnostic> mine;
  if (local) mine.push_back(*local);
  auto all = gather_diagnostics(mine, comm);
  if (!all.empty()) issues.push_back(std::move(all.front()));
  return any_rank(local.has_value(), comm);
}

struct TraResult {
  bool failed = false;       // a fatal error (reported), the same on every rank
  bool row_problem = false;  // rows to refuse (in row_problems), the same on every rank
  Header header;
  Range range;
  FirstPass pass;
  std::vector<Diagnostic> row_problems;  // on rank 0: the first 5 of all ranks
  std::uint64_t deadlock_count = 0;
  std::vector<std::size_t> first_deadlocks;  // on rank 0: the first 5
};

TraResult read_tra(const MappedFile& file, const std::string& name, const LoadOptions& options,
                   std::vector<Diagnostic>& issues, MPI_Comm comm) {
  const Ranks ranks(comm);
  const auto text = file.text();
  TraResult out;
  auto& h = out.header;
  if (report_first(read_header(text, name, h), issues, comm)) {
    out.failed = true;
    return out;
  }
  // The byte ranges: equal cuts moved to row starts (a running maximum keeps them ordered
  // whatever the file holds).
  const std::size_t body_size = text.size() - h.body;
  const auto cut = [&](int r) {
    return h.body + static_cast<std::size_t>(static_cast<double>(body_size) * r / ranks.size);
  };
  auto starts = all_gather(row_start(text, h.body, cut(ranks.rank)), comm);
  for (std::size_t r = 1; r < starts.size(); ++r) starts[r] = std::max(starts[r], starts[r - 1]);
  auto& range = out.range;
  const auto rank = static_cast<std::size_t>(ranks.rank);
  range.begin = starts[rank];
  range.end = rank + 1 < starts.size() ? starts[rank + 1] : text.size();
  const auto mine = text.substr(range.begin, range.end - range.begin);
  range.first_line =
      count_newlines(text.substr(0, h.body)) + 1 + sum_before(count_newlines(mine), comm);
  // Ownership: from each rank's first source (a suffix minimum, so that ranges stay ordered
  // and cover 0..n-1 even for an unsorted file, whose order error some rank then reports).
  std::uint64_t first_source = h.n;
  for (std::size_t at = range.begin; at < range.end;) {
    std::size_t next;
    auto line = line_at(text, at, next);
    at = next;
    if (skipped(line)) continue;
    if (auto s = source_of(line)) first_source = std::min<std::uint64_t>(*s, h.n);
    break;
  }
  auto firsts = all_gather(first_source, comm);
  for (std::size_t r = firsts.size() - 1; r-- > 0;) firsts[r] = std::min(firsts[r], firsts[r + 1]);
  range.own_first = rank == 0 ? 0 : static_cast<PetscInt>(firsts[rank]);
  range.own_last = rank + 1 < firsts.size() ? static_cast<PetscInt>(firsts[rank + 1])
                                            : static_cast<PetscInt>(h.n);

  auto& pass = out.pass;
  pass = first_pass(text, range, name, h.n, options);
  // Errors across ranks, in file order within this rank: the first transition out of order
  // with the previous rank's last, more transitions than declared, then the range's own.
  std::optional<Diagnostic> error = pass.error;
  const auto lasts = all_gather(pass.any ? pass.last_source : std::uint64_t{0}, comm);
  const auto anys = all_gather(pass.any ? 1 : 0, comm);
  for (std::size_t r = rank; r-- > 0;) {
    if (!anys[r]) continue;
    if (pass.any && pass.first_source < lasts[r])
      error = error_at(name, pass.first_line,
                       "transitions out of order: state " + std::to_string(pass.first_source) +
                           " after state " + std::to_string(lasts[r]) +
                           "; the distributed reader needs them sorted by source state, as PRISM "
                           "writes them (hrisk export writes them so)",
                       pass.first_text, 1, std::to_string(pass.first_source).size());
    break;
  }
  const auto before = sum_before(pass.transitions, comm);
  if (before + pass.transitions > h.m &&
      (!error || error->line > nth_transition(text, range, h.m - std::min(before, h.m)).first)) {
    const auto k = h.m - std::min(before, h.m);
    auto [ln, line] = nth_transition(text, range, k);
    error = error_at(name, ln,
                     "more transitions than the header (line " + std::to_string(h.line) +
                         ") declares: expected " + std::to_string(h.m));
  }
  if (report_first(error, issues, comm)) {
    out.failed = true;
    return out;
  }
  const auto total = sum_ranks(pass.transitions, comm);
  if (total != h.m) {
    const std::size_t lines = count_newlines(text) + (!text.empty() && text.back() != '\n');
    if (ranks.rank == 0)
      issues.push_back(error_at(name, lines,
                                "the file ends after " + std::to_string(total) +
                                    " transitions, but the header (line " + std::to_string(h.line) +
                                    ") declares " + std::to_string(h.m) + " (truncated file?)"));
    out.failed = true;
    return out;
  }
  out.row_problems = gather_diagnostics(pass.row_problems, comm);
  if (out.row_problems.size() > 5) out.row_problems.resize(5);
  out.deadlock_count = sum_ranks(pass.deadlocks.size(), comm);
  {
    std::vector<Diagnostic> first;  // the first 5 deadlocks of this rank, as numbers
    for (std::size_t k = 0; k < pass.deadlocks.size() && k < 5; ++k)
      first.push_back({.line = static_cast<std::size_t>(pass.deadlocks[k])});
    for (const auto& d : gather_diagnostics(first, comm))
      if (out.first_deadlocks.size() < 5) out.first_deadlocks.push_back(d.line);
  }
  out.row_problem = any_rank(!pass.row_problems.empty(), comm);
  return out;
}

/// The second pass: the rows of the range into the preallocated matrix.
void fill_matrix(std::string_view text, const TraResult& tra, const std::string& name,
                 const LoadOptions& options, Model& model, MPI_Comm comm) {
  const auto& r = tra.range;
  const PetscInt local = r.own_last - r.own_first;
  const auto n = static_cast<PetscInt>(tra.header.n);
  Mat A;
  ok(MatCreate(comm, &A), "MatCreate");
  model.matrix = MatHandle(A);
  ok(MatSetSizes(A, local, local, n, n), "MatSetSizes");
  ok(MatSetType(A, MATMPIAIJ), "MatSetType");
  ok(MatMPIAIJSetPreallocation(A, 0, tra.pass.diagonal.data(), 0, tra.pass.off_diagonal.data()),
     "MatMPIAIJSetPreallocation");
  ok(MatSetOption(A, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE), "MatSetOption");
  std::vector<PetscInt> cols;
  std::vector<PetscScalar> vals;
  std::optional<Diagnostic> error;
  scan(
      text, r, name, tra.header.n, error,
      [](const Transition&, std::size_t, std::string_view) { return true; },
      [&](Row& row) {
        finish_row(row, options, nullptr);
        cols.clear();
        vals.clear();
        for (const auto& [j, p] : row.entries) {
          cols.push_back(j);
          vals.push_back(p);
        }
        const auto i = static_cast<PetscInt>(row.source);
        ok(MatSetValues(A, 1, &i, static_cast<PetscInt>(cols.size()), cols.data(), vals.data(),
                        INSERT_VALUES),
           "MatSetValues");
      });
  const PetscScalar one = 1.0;
  for (PetscInt i : tra.pass.deadlocks)
    ok(MatSetValues(A, 1, &i, 1, &i, &one, INSERT_VALUES), "MatSetValues");
  ok(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
  ok(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
  std::uint64_t nnz = 0;
  for (PetscInt i = 0; i < local; ++i)
    nnz += static_cast<std::uint64_t>(tra.pass.diagonal[static_cast<std::size_t>(i)] +
                                      tra.pass.off_diagonal[static_cast<std::size_t>(i)]);
  model.num_transitions = sum_ranks(nnz, comm);
}

/// The first error of the serial parser's reporter, if it reported one.
std::optional<Diagnostic> first_error(const std::vector<Diagnostic>& issues) {
  if (issues.empty()) return std::nullopt;
  return issues.front();
}

/// A side file (`.lab`, `.sta`) as read_lab and read_sta start from it: this rank's rows, the
/// file mapped, and the reporter that the serial readers' parsers write their errors to (into
/// `found`; it refers to it, so a SideFile stays where it is made).
struct SideFile {
  SideFile(const std::filesystem::path& path, const Model& m)
      : file(path.string()),
        n(static_cast<std::size_t>(m.num_states)),
        first(static_cast<std::size_t>(m.first)),
        last(static_cast<std::size_t>(m.last)) {}
  SideFile(const SideFile&) = delete;
  SideFile& operator=(const SideFile&) = delete;

  /// Maps the file on every rank; false, with the failure reported, if a rank could not.
  bool open(std::vector<Diagnostic>& issues, MPI_Comm comm) {
    std::optional<Diagnostic> error;
    if (auto e = open_file(mapped, file)) error = error_at(file, 0, *e);
    text = mapped.text();
    return !report_first(error, issues, comm);
  }

  std::string file;  // the path, as diagnostics name it
  std::size_t n, first, last;
  MappedFile mapped;
  std::string_view text;
  std::vector<Diagnostic> found;
  models::detail::Reporter reporter{file, found};
};

/// This rank's share of a side file's body (the text after the header line, from `body`):
/// equal cuts moved forward to line starts, so whole lines; and the number of lines of the
/// file before it: the header's line number (the serial readers count on from it) plus the
/// earlier ranks' newlines.
struct OwnLines {
  std::string_view text;
  std::uint64_t lines_before = 0;
};

OwnLines own_lines(std::string_view text, std::size_t body, std::size_t header_line,
                   MPI_Comm comm) {
  const Ranks ranks(comm);
  const std::size_t body_size = text.size() - body;
  const auto start_of = [&](int rank) {
    if (rank >= ranks.size) return text.size();
    auto p = body + static_cast<std::size_t>(static_cast<double>(body_size) * rank / ranks.size);
    while (p > body && p < text.size() && text[p - 1] != '\n') ++p;
    return p;
  };
  const std::size_t begin = start_of(ranks.rank), end = start_of(ranks.rank + 1);
  const auto newlines = [](std::string_view t) {
    return static_cast<std::uint64_t>(std::count(t.begin(), t.end(), '\n'));
  };
  OwnLines out{text.substr(begin, end - begin), 0};
  out.lines_before = header_line + sum_before(newlines(out.text), comm);
  return out;
}

/// The rank that owns state s: the last whose rows start at or before it (`firsts` from
/// all_gather; an empty rank shares its successor's first row).
std::size_t owner_of(const std::vector<std::uint64_t>& firsts, std::uint64_t s) {
  return static_cast<std::size_t>(std::upper_bound(firsts.begin(), firsts.end(), s) -
                                  firsts.begin() - 1);
}

/// Sends outgoing[q] to rank q in one MPI_Alltoallv and returns this rank's own share
/// followed by what the other ranks sent it, in rank order. Nothing, on every rank, if a
/// count or offset of the message would exceed MPI's int (2^31 - 1 values).
template <typename T>
std::optional<std::vector<T>> exchange(std::vector<std::vector<T>>& outgoing, MPI_Datatype type,
                                       MPI_Comm comm) {
  const Ranks ranks(comm);
  const std::size_t size = outgoing.size(), self = static_cast<std::size_t>(ranks.rank);
  constexpr auto kMax = static_cast<std::size_t>(std::numeric_limits<int>::max());
  std::size_t total = 0;
  for (std::size_t q = 0; q < size; ++q)
    if (q != self) total += outgoing[q].size();
  if (any_rank(total > kMax, comm)) return std::nullopt;
  std::vector<int> send_counts(size, 0), recv_counts(size), send_at(size), recv_at(size);
  std::vector<T> send;
  send.reserve(total);
  for (std::size_t q = 0; q < size; ++q) {
    send_at[q] = static_cast<int>(send.size());
    if (q == self) continue;
    send_counts[q] = static_cast<int>(outgoing[q].size());
    send.insert(send.end(), outgoing[q].begin(), outgoing[q].end());
    std::vector<T>().swap(outgoing[q]);
  }
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm);
  std::size_t received = 0;
  for (std::size_t q = 0; q < size; ++q) {
    recv_at[q] = static_cast<int>(std::min(received, kMax));
    received += static_cast<std::size_t>(recv_counts[q]);
  }
  if (any_rank(received > kMax, comm)) return std::nullopt;
  std::vector<T> out = std::move(outgoing[self]);
  const std::size_t mine = out.size();
  out.resize(mine + received);
  MPI_Alltoallv(send.data(), send_counts.data(), send_at.data(), type, out.data() + mine,
                recv_counts.data(), recv_at.data(), type, comm);
  return out;
}

/// exchange(), with its failure reported (by rank 0, for the file) when it fails.
template <typename T>
std::optional<std::vector<T>> exchange_or_report(std::vector<std::vector<T>>& outgoing,
                                                 MPI_Datatype type, const std::string& file,
                                                 std::vector<Diagnostic>& issues, MPI_Comm comm) {
  auto received = exchange(outgoing, type, comm);
  if (received) return received;
  std::optional<Diagnostic> error;
  if (Ranks(comm).rank == 0)
    error = error_at(file, 0,
                     "more values of this file go from one rank to the others (or to one rank "
                     "from them) than one MPI message can carry (2^31 - 1); run with more ranks");
  report_first(error, issues, comm);
  return std::nullopt;
}

/// The `.lab` file by byte ranges, as the `.tra`: every rank parses the header, then the
/// whole lines of its own share of the body with the serial reader's line parser; the labels
/// of states that another rank owns go to it in one MPI_Alltoallv. A rank holds its own rows'
/// labels only (a byte a state a label). Errors are the serial reader's, located by the line
/// in the file; the first in file order is reported.
bool read_lab(const std::filesystem::path& path, Model& m, std::vector<LocalLabel>& labels,
              std::vector<Diagnostic>& issues, MPI_Comm comm) {
  namespace md = models::detail;
  const Ranks ranks(comm);
  SideFile f(path, m);
  if (!f.open(issues, comm)) return false;
  const std::string& file = f.file;
  const std::string_view text = f.text;
  const auto n = f.n, first = f.first, last = f.last;
  auto& found = f.found;
  auto& r = f.reporter;
  // The header: the same on every rank, and so is its error (the memory check takes the
  // largest rank's rows: a byte a state a label).
  std::uint64_t widest = last - first;
  MPI_Allreduce(MPI_IN_PLACE, &widest, 1, MPI_UINT64_T, MPI_MAX, comm);
  auto header = md::parse_lab_header(text, n, static_cast<double>(widest) + 16, r);
  if (report_first(first_error(found), issues, comm)) return false;
  const auto own = own_lines(text, header->body, header->line, comm);

  for (const auto& name : header->names)
    labels.push_back({name, std::vector<char>(last - first, 0)});
  const auto firsts = all_gather(first, comm);
  std::vector<std::vector<std::uint64_t>> outgoing(static_cast<std::size_t>(ranks.size));
  md::parse_lab_lines(own.text, own.lines_before, n, *header, r,
                      [&](std::size_t s, const std::vector<std::size_t>& slots) {
                        if (s >= first && s < last) {
                          for (auto slot : slots) labels[slot].states[s - first] = 1;
                          return;
                        }
                        auto& to = outgoing[owner_of(firsts, s)];
                        for (auto slot : slots) to.insert(to.end(), {s, slot});
                      });
  if (report_first(first_error(found), issues, comm)) return false;

  // (state, slot) pairs to their owners.
  auto received = exchange_or_report(outgoing, MPI_UINT64_T, file, issues, comm);
  if (!received) return false;
  for (std::size_t k = 0; k + 1 < received->size(); k += 2)
    labels[(*received)[k + 1]].states[(*received)[k] - first] = 1;

  // "init" declared and carried by a state (reported by rank 0, at the header).
  std::uint64_t init_states = 0;
  for (const auto& l : labels)
    if (l.name == "init")
      init_states = static_cast<std::uint64_t>(std::count(l.states.begin(), l.states.end(), 1));
  std::optional<Diagnostic> init_error;
  if (auto problem = md::lab_init_problem(*header, sum_ranks(init_states, comm));
      problem && ranks.rank == 0)
    init_error = error_at(file, header->line, *problem);
  return !report_first(init_error, issues, comm);
}

/// The `.sta` file by byte ranges: every rank parses the header, then the whole lines of its
/// share with the serial reader's line parser (models/detail/prism_explicit_parts.hpp), and
/// sends each line's state, line number and values to the state's owner (one MPI_Alltoallv).
/// The checks that need the other lines are made over all ranks: a state listed twice by its
/// owner, a column's booleans and numbers mixed from each kind's first position in the file
/// (an MPI_Allreduce), the states missing by a sum. Every check has a position in the file
/// (line, then the order within the line that the serial reader checks in), and the least
/// position over the ranks is the error reported: the serial reader's first error, in its
/// words. A rank holds its own rows' values only (8 bytes a state a variable).
bool read_sta(const std::filesystem::path& path, Model& m, std::vector<Diagnostic>& issues,
              MPI_Comm comm) {
  namespace md = models::detail;
  const Ranks ranks(comm);
  SideFile f(path, m);
  if (!f.open(issues, comm)) return false;
  auto header = md::parse_sta_header(f.text, f.reporter);
  if (report_first(first_error(f.found), issues, comm)) return false;
  const std::string& file = f.file;
  const auto n = f.n, first = f.first, last = f.last;
  const std::size_t k = header->names.size();
  const auto own = own_lines(f.text, header->body, header->line, comm);

  // Positions: line * slots + the order within the line; kNone: no such check.
  const std::uint64_t slots = md::sta_value_order(k) + 2;
  constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();
  const auto position = [&](std::uint64_t ln, std::size_t order) { return ln * slots + order; };
  struct Candidate {
    std::uint64_t position = kNone;
    std::string message;
    void offer(std::uint64_t p, std::string text) {
      if (p < position) position = p, message = std::move(text);
    }
  } mine;
  std::vector<std::uint64_t> first_boolean(k, kNone), first_number(k, kNone), any_real(k, 0);

  // Records (state, line, k values) for the owners, this rank's own among them.
  const std::size_t record = 2 + k;
  const auto firsts = all_gather(first, comm);
  std::vector<std::vector<double>> outgoing(static_cast<std::size_t>(ranks.size));
  md::Lines lines(own.text);
  std::string_view line;
  while (lines.next(line)) {
    const auto ln = own.lines_before + lines.number();
    auto parsed = md::parse_sta_line(line, n, *header);
    if (!parsed.has_state) {
      mine.offer(position(ln, parsed.error_order), std::move(*parsed.error));
      break;
    }
    for (std::size_t v = 0; v < parsed.kinds.size(); ++v) {
      const auto at = position(ln, md::sta_value_order(v) + 1);
      auto& first_of_kind =
          parsed.kinds[v] == md::StaKind::boolean ? first_boolean[v] : first_number[v];
      first_of_kind = std::min(first_of_kind, at);
      if (parsed.kinds[v] == md::StaKind::real) any_real[v] = 1;
    }
    parsed.values.resize(k, 0.0);  // a line with an error: its state still counts as listed
    auto& to = outgoing[owner_of(firsts, parsed.state)];
    to.push_back(static_cast<double>(parsed.state));
    to.push_back(static_cast<double>(ln));
    to.insert(to.end(), parsed.values.begin(), parsed.values.end());
    if (parsed.error) {
      mine.offer(position(ln, parsed.error_order), std::move(*parsed.error));
      break;
    }
  }
  const std::uint64_t lines_to_end = own.lines_before + lines.number();

  auto received = exchange_or_report(outgoing, MPI_DOUBLE, file, issues, comm);
  if (!received) return false;
  // The owner's checks: each state once (the second listing is the error).
  const std::size_t local = last - first;
  std::vector<std::uint64_t> listed_at(local, kNone);  // the first listing's line
  std::vector<double> values(local * k, 0.0);
  std::uint64_t listed = 0;
  for (std::size_t at = 0; at + record <= received->size(); at += record) {
    const auto s = static_cast<std::size_t>((*received)[at]) - first;
    const auto ln = static_cast<std::uint64_t>((*received)[at + 1]);
    if (listed_at[s] == kNone) {
      ++listed;
    } else {
      // Two listings: the later one is at fault.
      mine.offer(position(std::max(ln, listed_at[s]), 0), md::sta_listed_twice_message(first + s));
      if (ln > listed_at[s]) continue;
    }
    listed_at[s] = ln;
    std::copy_n(received->begin() + static_cast<std::ptrdiff_t>(at + 2), k,
                values.begin() + static_cast<std::ptrdiff_t>(s * k));
  }
  // Columns: the first kind in the file is the column's; the other kind's first value mixes.
  MPI_Allreduce(MPI_IN_PLACE, first_boolean.data(), static_cast<int>(k), MPI_UINT64_T, MPI_MIN,
                comm);
  MPI_Allreduce(MPI_IN_PLACE, first_number.data(), static_cast<int>(k), MPI_UINT64_T, MPI_MIN,
                comm);
  MPI_Allreduce(MPI_IN_PLACE, any_real.data(), static_cast<int>(k), MPI_UINT64_T, MPI_MAX, comm);
  if (ranks.rank == 0)
    for (std::size_t v = 0; v < k; ++v)
      if (first_boolean[v] != kNone && first_number[v] != kNone)
        mine.offer(std::max(first_boolean[v], first_number[v]),
                   md::sta_mixed_message(header->names[v]));

  std::uint64_t least = mine.position;
  MPI_Allreduce(MPI_IN_PLACE, &least, 1, MPI_UINT64_T, MPI_MIN, comm);
  std::optional<Diagnostic> error;
  if (least != kNone) {
    if (mine.position == least) error = error_at(file, least / slots, mine.message);
  } else {
    // Every state listed: the lowest missing one, at the end of the file.
    std::uint64_t missing = kNone;
    for (std::size_t s = 0; s < local && missing == kNone; ++s)
      if (listed_at[s] == kNone) missing = first + s;
    MPI_Allreduce(MPI_IN_PLACE, &missing, 1, MPI_UINT64_T, MPI_MIN, comm);
    std::uint64_t end_line = lines_to_end;
    MPI_Allreduce(MPI_IN_PLACE, &end_line, 1, MPI_UINT64_T, MPI_MAX, comm);
    const auto total = sum_ranks(listed, comm);
    if (missing != kNone && ranks.rank == 0)
      error = error_at(file, end_line, md::sta_missing_message(total, n, missing));
  }
  if (report_first(error, issues, comm)) return false;

  for (std::size_t v = 0; v < k; ++v) {
    const auto type = first_boolean[v] != kNone ? LocalVariable::Type::boolean
                      : any_real[v] != 0        ? LocalVariable::Type::real
                                                : LocalVariable::Type::integer;
    LocalVariable var{header->names[v], type, std::vector<double>(local)};
    for (std::size_t s = 0; s < local; ++s) var.values[s] = values[s * k + v];
    m.variables.push_back(std::move(var));
  }
  return true;
}

}  // namespace

LoadResult load(const Paths& paths, const LoadOptions& options, MPI_Comm comm) {
  LoadResult result;
  const Ranks ranks(comm);
  const std::string name = paths.tra.string();
  MappedFile file;
  {
    std::optional<Diagnostic> error;
    if (auto e = open_file(file, paths.tra)) error = error_at(name, 0, *e);
    if (report_first(error, result.issues, comm)) return result;
  }
  auto tra = read_tra(file, name, options, result.issues, comm);
  if (tra.failed) return result;
  Model model;
  model.num_states = static_cast<PetscInt>(tra.header.n);
  model.first = tra.range.own_first;
  model.last = tra.range.own_last;
  const auto local = static_cast<std::size_t>(model.local_size());

  // Labels, then variables (the serial reader's order: their errors come before the rows').
  std::vector<LocalLabel> labels;
  if (paths.lab && !read_lab(*paths.lab, model, labels, result.issues, comm)) return result;
  if (paths.sta && !read_sta(*paths.sta, model, result.issues, comm)) return result;
  if (tra.row_problem) {
    for (auto& d : tra.row_problems) result.issues.push_back(std::move(d));
    return result;
  }
  fill_matrix(file.text(), tra, name, options, model, comm);

  // "init" and "deadlock" first (the fixed deadlocks merged into a "deadlock" of the file).
  LocalLabel init{"init", std::vector<char>(local, 0)};
  LocalLabel deadlock{"deadlock", std::vector<char>(local, 0)};
  bool has_init = false;
  for (auto& l : labels) {
    if (l.name == "init") {
      init.states = l.states;
      has_init = true;
    } else if (l.name == "deadlock") {
      deadlock.states = l.states;
    }
  }
  if (!has_init && model.first == 0 && local > 0) init.states[0] = 1;
  for (PetscInt s : tra.pass.deadlocks)
    deadlock.states[static_cast<std::size_t>(s - model.first)] = 1;
  model.num_initial = sum_ranks(
      static_cast<std::uint64_t>(std::count(init.states.begin(), init.states.end(), 1)), comm);
  model.labels.push_back(std::move(init));
  model.labels.push_back(std::move(deadlock));
  for (auto& l : labels)
    if (l.name != "init" && l.name != "deadlock") model.labels.push_back(std::move(l));

  if (tra.deadlock_count > 0 && ranks.rank == 0)
    result.issues.push_back({.severity = Severity::warning,
                             .message = models::detail::fixed_deadlocks_message(
                                 tra.deadlock_count, tra.first_deadlocks),
                             .file = name});
  result.model = std::move(model);
  return result;
}

}  // namespace hrisk::distributed
