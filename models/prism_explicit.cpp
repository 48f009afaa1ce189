// PRISM explicit files (.tra, .lab, .sta), read and written as PRISM 4.10 does; see
// ../shared/PRISM-FORMATS.md. The reader is hand-written over a memory-mapped file with
// std::from_chars and parses the .tra straight into the CSR arrays (no triplet list), with
// two threads for files above 16 MB; see read_tra and docs/model-formats.md for the figures.
#include "models/prism_explicit.hpp"

#include <unistd.h>

#include "models/detail/prism_explicit.hpp"
#include "models/detail/prism_explicit_parts.hpp"
#include "models/detail/prism_rewards.hpp"
#include "models/detail/text_input.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <string_view>
#include <system_error>
#include <thread>
#include <tuple>
#include <unordered_set>

namespace hrisk::models {

ExplicitPaths sibling_paths(const std::filesystem::path& tra) {
  ExplicitPaths paths{tra, std::nullopt, std::nullopt};
  // The name itself, not what it leads to (lstat): a dangling or looping symbolic link is a
  // sibling the load then reports, never one it skips.
  auto there = [](const std::filesystem::path& p) {
    std::error_code ec;
    return std::filesystem::exists(std::filesystem::symlink_status(p, ec));
  };
  for (auto [ext, slot] : {std::pair{".lab", &paths.lab}, std::pair{".sta", &paths.sta}}) {
    auto p = tra;
    p.replace_extension(ext);
    if (there(p)) {
      *slot = p;
      paths.found.push_back(p);
    }
  }
  for (auto [ext, list] :
       {std::pair{".srew", &paths.state_rewards}, std::pair{".trew", &paths.transition_rewards}}) {
    auto p = tra;
    p.replace_extension(ext);
    if (there(p)) {
      list->push_back(p);
      paths.found.push_back(p);
      continue;
    }
    const auto stem = tra.stem().string();
    for (int k = 1;; ++k) {
      p = tra.parent_path() / (stem + std::to_string(k) + ext);
      if (!there(p)) break;
      list->push_back(p);
      paths.found.push_back(p);
    }
  }
  return paths;
}

namespace {

using base::MappedFile;
using detail::field;
using detail::is_blank;
using detail::Lines;
using detail::parse_number;
using detail::quote;
using detail::Reporter;

/// `SOURCE TARGET PROBABILITY [ACTION]` by std::from_chars straight over the line (the hot
/// loop of the loader). False on anything unusual; detail::check_transition then explains.
bool parse_transition_fast(std::string_view line, std::size_t& s, std::size_t& t, double& p,
                           std::string_view& prob_text) {
  const char* c = line.data();
  const char* e = c + line.size();
  auto skip = [&] {
    while (c < e && is_blank(*c)) ++c;
  };
  auto ends_token = [&](const char* q) { return q == e || is_blank(*q); };
  skip();
  auto r1 = std::from_chars(c, e, s);
  if (r1.ec != std::errc() || r1.ptr == e || !is_blank(*r1.ptr)) return false;
  c = r1.ptr;
  skip();
  auto r2 = std::from_chars(c, e, t);
  if (r2.ec != std::errc() || r2.ptr == e || !is_blank(*r2.ptr)) return false;
  c = r2.ptr;
  skip();
  auto r3 = std::from_chars(c, e, p);
  if (r3.ec != std::errc() || !ends_token(r3.ptr)) return false;
  prob_text = std::string_view(c, static_cast<std::size_t>(r3.ptr - c));
  c = r3.ptr;
  skip();
  if (c == e) return true;
  while (c < e && !is_blank(*c)) ++c;  // the action name
  skip();
  return c == e;
}

}  // namespace

std::optional<detail::LineProblem> detail::check_transition(std::string_view line, std::size_t n,
                                                            std::size_t& s, std::size_t& t,
                                                            double& p) {
  auto fs = field(line), ft = field(line), fp = field(line);
  if (!parse_number(fs, s))
    return LineProblem{"expected a source state index (a non-negative integer), found " + quote(fs),
                       fs};
  if (ft.empty())
    return LineProblem{"expected 'SOURCE TARGET PROBABILITY', the line ends after the source", {}};
  if (!parse_number(ft, t))
    return LineProblem{"expected a target state index (a non-negative integer), found " + quote(ft),
                       ft};
  if (fp.empty())
    return LineProblem{"expected 'SOURCE TARGET PROBABILITY', the line ends before the probability",
                       {}};
  if (!parse_number(fp, p))
    return LineProblem{"expected a probability (a number in [0, 1]), found " + quote(fp), fp};
  // An optional action name may follow; anything after it is an error.
  field(line);
  if (auto extra = field(line); !extra.empty())
    return LineProblem{"expected at most 4 fields 'SOURCE TARGET PROBABILITY [ACTION]'", extra};
  if (s >= n || t >= n)
    return LineProblem{"state index " + std::to_string(s >= n ? s : t) +
                           " out of range: the header declares " + std::to_string(n) +
                           " states (0.." + std::to_string(n - 1) + ")",
                       s >= n ? fs : ft};
  if (!(p >= 0.0 && p <= 1.0))
    return LineProblem{"probability " + std::string(fp) + " is outside [0, 1]", fp};
  return std::nullopt;
}

std::string detail::duplicate_transition_message(std::size_t source, std::size_t target) {
  return "duplicate transition " + std::to_string(source) + " -> " + std::to_string(target) +
         " (allow summing duplicates to add them up, as PRISM does)";
}

std::string detail::row_sum_message(std::size_t source, double sum, double tolerance) {
  return "the probabilities out of state " + std::to_string(source) + " sum to " + fmt_double(sum) +
         ", expected 1 (tolerance " + fmt_double(tolerance) + ")";
}

std::string detail::summed_transition_message(std::size_t source, std::size_t target, double p) {
  return "summed transition " + std::to_string(source) + " -> " + std::to_string(target) +
         " has probability " + fmt_double(p) + ", expected at most 1";
}

namespace {

/// The finished `.tra`: the CSR matrix, the states given a self-loop, and the row problems
/// (duplicates, row sums), which are reported after the `.lab` and `.sta` files are read,
/// as DtmcBuilder::build reported them.
struct TraContents {
  std::size_t num_states = 0;
  TransitionMatrix matrix;
  std::vector<std::size_t> deadlocks;
  std::vector<FileIssue> row_issues;
};

struct TraHeader {
  std::size_t n = 0, m = 0;
  std::size_t line = 0;   // the header's line number
  std::string_view body;  // the text after the header line
};

/// The machine's physical memory in bytes (a large number where it cannot be read).
std::size_t physical_memory() {
  const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || size <= 0) return std::numeric_limits<std::size_t>::max();
  return static_cast<std::size_t>(pages) * static_cast<std::size_t>(size);
}

bool read_tra_header(std::string_view text, TraHeader& h, Reporter& r, std::size_t memory_limit,
                     bool memory_limit_given) {
  Lines lines(text);
  std::string_view line;
  if (!lines.next(line)) {
    r.error(0, "the file is empty; expected a header line 'STATES TRANSITIONS'");
    return false;
  }
  h.line = lines.number();
  h.body = lines.rest();
  const auto header = line;
  auto a = field(line), b = field(line), extra = field(line);
  if (!parse_number(a, h.n) || !parse_number(b, h.m) || !extra.empty()) {
    r.error(h.line, "expected a header 'STATES TRANSITIONS' (two non-negative integers), found " +
                        quote(header));
    return false;
  }
  if (h.n == 0) {
    r.error(h.line, "the header declares 0 states; a DTMC needs at least one");
    return false;
  }
  if (h.n > static_cast<std::size_t>(std::numeric_limits<int>::max()) ||
      h.m > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    r.error(h.line, "the header declares more than 2^31-1 states or transitions");
    return false;
  }
  // What the model will take (the documented bound, with every state a deadlock given a
  // self-loop at worst), refused before anything is allocated when it exceeds the limit.
  const double need = 12.0 * static_cast<double>(h.m + h.n) + 40.0 * static_cast<double>(h.n);
  if (need > static_cast<double>(memory_limit)) {
    char message[160];
    std::snprintf(message, sizeof message,
                  "the header declares %zu states and %zu transitions: the model would need up to "
                  "%.3g GB, more than the limit of %.3g GB",
                  h.n, h.m, need / 1e9, static_cast<double>(memory_limit) / 1e9);
    r.error(h.line, std::string(message) + (memory_limit_given ? "" : " (this machine's memory)") +
                        "; is the header right?");
    return false;
  }
  return true;
}

/// The first of several chunks that failed (`none` if none yet). A chunk gives up once an
/// earlier one has failed, since its result no longer matters; a later chunk never stops an
/// earlier one.
class FirstFailure {
 public:
  explicit FirstFailure(std::size_t none) : first_(none) {}
  void fail(std::size_t chunk) {
    std::size_t seen = first_.load();
    while (chunk < seen && !first_.compare_exchange_weak(seen, chunk)) {
    }
  }
  bool before(std::size_t chunk) const { return first_.load(std::memory_order_relaxed) < chunk; }

 private:
  std::atomic<std::size_t> first_;
};

/// The end of the line at `c`, if it ends there: blanks, then '\n', "\r\n" or the end of the
/// text (also "\r" at the end). Returns the start of the next line, or null.
inline const char* line_end(const char* c, const char* e) {
  while (c < e && is_blank(*c)) ++c;
  if (c == e) return e;
  if (*c == '\n') return c + 1;
  if (*c == '\r' && (c + 1 == e || c[1] == '\n')) return c + 1 == e ? e : c + 2;
  return nullptr;
}

/// The common line `SOURCE TARGET PROBABILITY [ACTION]`, parsed in place at `c` (no search
/// for the end of line first): returns the start of the next line, or null for anything
/// else, which then takes the general route (blank and comment lines, errors, odd forms).
inline const char* scan_transition(const char* c, const char* e, std::size_t& s, std::size_t& t,
                                   double& p) {
  if (c == e || static_cast<unsigned char>(*c - '0') > 9) return nullptr;
  auto r1 = std::from_chars(c, e, s);
  if (r1.ec != std::errc() || r1.ptr == e || !is_blank(*r1.ptr)) return nullptr;
  c = r1.ptr;
  while (c < e && is_blank(*c)) ++c;
  auto r2 = std::from_chars(c, e, t);
  if (r2.ec != std::errc() || r2.ptr == e || !is_blank(*r2.ptr)) return nullptr;
  c = r2.ptr;
  while (c < e && is_blank(*c)) ++c;
  auto r3 = std::from_chars(c, e, p);
  if (r3.ec != std::errc() || !(p >= 0.0 && p <= 1.0)) return nullptr;
  c = r3.ptr;
  if (c < e && !is_blank(*c) && *c != '\n' && *c != '\r') return nullptr;
  if (const char* next = line_end(c, e)) return next;
  while (c < e && is_blank(*c)) ++c;  // the action name
  while (c < e && !is_blank(*c) && *c != '\n' && *c != '\r') ++c;
  return line_end(c, e);
}

struct TraShape {
  std::size_t n = 0, m = 0, header_line = 0;
};

/// One slice of the `.tra` body (whole lines), read by one thread.
struct Chunk {
  std::string_view text;
  std::size_t line_base = 0;           // the chunk's line k is the file's line line_base + k
  std::size_t transitions_before = 0;  // transition lines in the chunks before this one
  std::size_t lines = 0;               // lines in the chunk, blank and comment lines included
  std::size_t transitions = 0;         // transition lines
  bool gave_up = false;           // stopped without an error: rows out of order, or told to stop
  std::vector<FileIssue> issues;  // the chunk's first error
  // The sorted route: the chunk's first and last source.
  bool any = false;
  std::size_t first_source = 0, last_source = 0;
  // The general route: transitions per source state, then the next free slot of each row.
  bool irregular = false;
  std::vector<std::uint32_t> rows;
};

/// Reads every line of a chunk in file order, handing each transition to `store(s, t, p)`
/// (which returns false to give up), and stops at the first error, which it reports exactly
/// as a line-by-line reading of the whole file would. `stop()` is polled now and then.
template <typename Store, typename Stop>
void parse_chunk(Chunk& c, const TraShape& shape, const std::string& file, Store&& store,
                 Stop&& stop) {
  Reporter r{file, c.issues};
  const char* p = c.text.data();
  const char* const e = p + c.text.size();
  std::size_t ln = c.line_base;
  std::size_t count = c.transitions_before;
  const std::size_t n = shape.n;
  while (p < e) {
    ++ln;
    std::size_t s = 0, t = 0;
    double prob = 0;
    const char* next = scan_transition(p, e, s, t, prob);
    if (next == nullptr || s >= n || t >= n || count == shape.m) {
      // The general route: the whole line, as Lines and the first reader saw it.
      const char* eol =
          static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(e - p)));
      std::string_view line(p, static_cast<std::size_t>((eol == nullptr ? e : eol) - p));
      next = eol == nullptr ? e : eol + 1;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      const auto first = line.find_first_not_of(" \t");
      if (first == std::string_view::npos || line[first] == '#') {
        p = next;
        continue;
      }
      if (count == shape.m) {
        r.error(ln, "more transitions than the header (line " + std::to_string(shape.header_line) +
                        ") declares: expected " + std::to_string(shape.m));
        break;
      }
      std::string_view fp;
      if (!parse_transition_fast(line, s, t, prob, fp) || s >= n || t >= n ||
          !(prob >= 0.0 && prob <= 1.0)) {
        // The slow path only runs to say precisely what is wrong with the line.
        if (auto problem = detail::check_transition(line, n, s, t, prob)) {
          r.error(ln, std::move(problem->message));
          break;
        }
      }
    }
    if (!store(s, t, prob)) {
      c.gave_up = true;
      break;
    }
    ++count;
    p = next;
    if ((count & 0xffff) == 0 && stop()) {
      c.gave_up = true;
      break;
    }
  }
  c.lines = ln - c.line_base;
  c.transitions = count - c.transitions_before;
}

/// Runs `work(k)` for every chunk k, chunk 0 on this thread and the others on their own.
template <typename Work>
void for_each_chunk(std::size_t chunks, Work work) {
  std::vector<std::thread> threads;
  for (std::size_t k = 1; k < chunks; ++k) threads.emplace_back(work, k);
  work(std::size_t{0});
  for (auto& t : threads) t.join();
}

/// Lines of `text` (which ends with '\n') if every one starts with a digit (so each is a
/// transition line, or an error); nothing otherwise. The sorted route's second thread needs
/// the first chunk's count before it starts, and this is what costs little: one vectorised
/// scan, no parsing.
std::optional<std::size_t> count_digit_lines(std::string_view text) {
  if (text.empty()) return 0;
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t size = text.size();
  if (static_cast<unsigned char>(b[0] - '0') > 9 || b[size - 1] != '\n') return std::nullopt;
  std::size_t newlines = 0, before_digit = 0;
  constexpr std::size_t kBlock = 1 << 15;  // uint16 counters cannot overflow within a block
  for (std::size_t at = 0; at + 1 < size; at += kBlock) {
    const std::size_t end = std::min(size - 1, at + kBlock);
    std::uint16_t nl = 0, nd = 0;
    for (std::size_t i = at; i < end; ++i) {
      const bool is_nl = b[i] == '\n';
      nl = static_cast<std::uint16_t>(nl + is_nl);
      nd = static_cast<std::uint16_t>(nd +
                                      (is_nl & (static_cast<unsigned char>(b[i + 1] - '0') <= 9)));
    }
    newlines += nl;
    before_digit += nd;
  }
  if (newlines != before_digit) return std::nullopt;
  return newlines + 1;
}

/// Rows [first, last) checked as DtmcBuilder::build checks them: targets sorted (std::sort
/// of the row in file order, as build() sorts), duplicates summed (and refused unless the
/// options allow them), sums within the tolerance. A row that shrinks keeps its slots; the
/// caller compacts.
struct RowCheck {
  std::vector<std::pair<std::size_t, std::string>> problems;  // (state, message), at most 5
  std::vector<std::pair<std::size_t, int>> shrunk;            // (state, new length)
};

void check_rows(std::size_t first, std::size_t last, const int* outer, int* inner, double* value,
                const BuildOptions& options, RowCheck& out) {
  auto report = [&](std::size_t state, std::string message) {
    if (out.problems.size() < 5) out.problems.emplace_back(state, std::move(message));
  };
  std::vector<std::pair<int, double>> scratch;
  const auto by_target = [](const auto& a, const auto& b) { return a.first < b.first; };
  for (std::size_t i = first; i < last; ++i) {
    const int b = outer[i], e = outer[i + 1];
    if (!std::is_sorted(inner + b, inner + e)) {
      scratch.clear();
      for (int k = b; k < e; ++k) scratch.emplace_back(inner[k], value[k]);
      std::sort(scratch.begin(), scratch.end(), by_target);
      for (int k = b; k < e; ++k) {
        inner[k] = scratch[static_cast<std::size_t>(k - b)].first;
        value[k] = scratch[static_cast<std::size_t>(k - b)].second;
      }
    }
    double sum = 0.0;
    int out_k = b;
    for (int k = b; k < e; ++k) {
      const int j = inner[k];
      const double p = value[k];
      if (out_k > b && inner[out_k - 1] == j) {
        if (!options.sum_duplicates)
          report(i, detail::duplicate_transition_message(i, static_cast<std::size_t>(j)));
        value[out_k - 1] += p;
      } else {
        inner[out_k] = j;
        value[out_k] = p;
        ++out_k;
      }
      sum += p;
    }
    if (std::abs(sum - 1.0) > options.row_sum_tolerance)
      report(i, detail::row_sum_message(i, sum, options.row_sum_tolerance));
    if (options.sum_duplicates) {
      for (int k = b; k < out_k; ++k)
        if (value[k] > 1.0 + options.row_sum_tolerance)
          report(i, detail::summed_transition_message(i, static_cast<std::size_t>(inner[k]),
                                                      value[k]));
    }
    if (out_k < e) out.shrunk.emplace_back(i, out_k - b);
  }
}

/// The line of the first transition out of each of `states` (0 if none), by one more pass.
std::vector<std::size_t> first_lines(const TraHeader& h, const std::vector<std::size_t>& states) {
  std::vector<std::size_t> lines_of(states.size(), 0);
  Lines lines(h.body);
  std::string_view line;
  std::size_t missing = states.size();
  while (missing > 0 && lines.next(line)) {
    std::string_view rest = line;
    std::size_t s = 0;
    if (!parse_number(field(rest), s)) continue;
    for (std::size_t k = 0; k < states.size(); ++k)
      if (states[k] == s && lines_of[k] == 0) {
        lines_of[k] = h.line + lines.number();
        --missing;
      }
  }
  return lines_of;
}

/// Cuts the body in `count` chunks of whole lines (fewer if it has too few lines).
std::vector<Chunk> cut_chunks(std::string_view body, std::size_t count) {
  std::vector<Chunk> chunks;
  std::size_t from = 0;
  for (std::size_t k = 1; k < count; ++k) {
    const auto cut = body.find('\n', std::max(from, body.size() * k / count));
    if (cut == std::string_view::npos || cut + 1 >= body.size()) break;
    chunks.emplace_back().text = body.substr(from, cut + 1 - from);
    from = cut + 1;
  }
  chunks.emplace_back().text = body.substr(from);
  return chunks;
}

/// Reports the first chunk's error (in file order) and returns true, if any chunk failed.
bool report_chunk_error(std::vector<Chunk>& chunks, Reporter& r) {
  for (auto& chunk : chunks) {
    if (chunk.issues.empty()) continue;
    for (auto& issue : chunk.issues) r.issues.push_back(std::move(issue));
    r.failed = true;
    return true;
  }
  return false;
}

enum class Route { done, failed, general };

/// The sorted route (PRISM writes rows in source order): one pass, each transition stored at
/// its place in file order, so the CSR arrays are written front to back; rows left empty get
/// their self-loop afterwards by one backward shift. The second chunk starts storing after
/// as many slots as the first chunk has lines (a vectorised count, not a parse). Gives up
/// (Route::general) when rows come out of order or the first chunk holds blank or comment
/// lines; any error before that point is final.
/// Long because the parallel chunk pass, the file-order error check, the starts of rows no chunk
/// saw and the backward self-loop shift all work in place on the one matrix's raw outer/inner/value
/// arrays.
Route read_sorted(const TraHeader& h, std::size_t parallel_chunks, Reporter& r, TraContents& out) {
  const std::size_t n = h.n;
  const TraShape shape{n, h.m, h.line};
  std::vector<Chunk> chunks = cut_chunks(h.body, parallel_chunks);
  const std::size_t nc = chunks.size();
  // Room for every line the file can hold (at least 6 bytes each) or the header's count,
  // whichever is smaller, and one self-loop per state: pages never written cost nothing.
  const std::size_t capacity = std::min(h.m, (h.body.size() + 1) / 6 + 1) + n;
  TransitionMatrix& matrix = out.matrix;
  matrix.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  matrix.resizeNonZeros(static_cast<Eigen::Index>(capacity));
  int* outer = matrix.outerIndexPtr();
  int* inner = matrix.innerIndexPtr();
  double* value = matrix.valuePtr();
  base::advise_huge_pages(inner, capacity * sizeof(int));
  base::advise_huge_pages(value, capacity * sizeof(double));

  FirstFailure failed(nc);
  std::atomic<bool> give_up{false};
  for_each_chunk(nc, [&](std::size_t k) {
    Chunk& c = chunks[k];
    if (k > 0) {
      // Lines (then transitions) before this chunk, from the chunks before it.
      std::size_t lines = 0;
      for (std::size_t j = 0; j < k; ++j) {
        auto count = count_digit_lines(chunks[j].text);
        if (!count) {
          give_up.store(true);
          c.gave_up = true;
          return;
        }
        lines += *count;
      }
      c.line_base = h.line + lines;
      c.transitions_before = lines;
    } else {
      c.line_base = h.line;
    }
    std::size_t pos = c.transitions_before;
    std::size_t prev = 0;
    auto store = [&](std::size_t s, std::size_t t, double p) {
      if (!c.any) {
        c.any = true;
        c.first_source = prev = s;
      } else if (s != prev) {
        if (s < prev) return false;
        // Rows prev+1 .. s start here. Relaxed atomic stores: if a later chunk turns out
        // to start below this one, both may write a row's start before the route gives up.
        for (std::size_t row = prev + 1; row <= s; ++row)
          std::atomic_ref<int>(outer[row]).store(static_cast<int>(pos), std::memory_order_relaxed);
        prev = s;
      }
      if (pos >= capacity) return false;  // cannot happen (see capacity); never write past it
      inner[pos] = static_cast<int>(t);
      value[pos] = p;
      ++pos;
      return true;
    };
    parse_chunk(c, shape, r.file, store,
                [&] { return failed.before(k) || give_up.load(std::memory_order_relaxed); });
    c.last_source = prev;
    if (!c.issues.empty() || c.gave_up) failed.fail(k);
  });
  // In file order: an error counts if every chunk before it was read to its end.
  for (auto& chunk : chunks) {
    if (!chunk.issues.empty()) {
      report_chunk_error(chunks, r);
      return Route::failed;
    }
    if (chunk.gave_up) return Route::general;
  }
  std::size_t total = 0;
  for (std::size_t k = 0; k < nc; ++k) {
    if (k > 0 && chunks[k].any && chunks[k - 1].any &&
        chunks[k].first_source < chunks[k - 1].last_source)
      return Route::general;
    total += chunks[k].transitions;
  }
  if (total != h.m) {
    r.error(chunks.back().line_base + chunks.back().lines,
            "the file ends after " + std::to_string(total) + " transitions, but the header (line " +
                std::to_string(h.line) + ") declares " + std::to_string(h.m) +
                " (truncated file?)");
    return Route::failed;
  }
  // The starts of the rows no chunk saw begin (the rows before the first source are empty,
  // rows between two chunks' sources start where the later chunk does).
  std::size_t row = 0;
  for (const auto& chunk : chunks) {
    if (!chunk.any) continue;
    for (; row <= chunk.first_source; ++row)
      outer[row] = static_cast<int>(chunk.transitions_before);
    row = chunk.last_source + 1;
  }
  for (; row <= n; ++row) outer[row] = static_cast<int>(total);
  // Empty rows get PRISM's self-loop: shift everything after each of them one slot right,
  // from the back, in blocks between empty rows.
  std::size_t empty = 0;
  for (std::size_t s = 0; s < n; ++s) empty += outer[s] == outer[s + 1];
  if (total + empty > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    r.error(0, "the model is too large (more than 2^31-1 states or transitions)");
    return Route::failed;
  }
  if (empty > 0) {
    int shift = static_cast<int>(empty);
    int next = outer[n];  // the old start of row i + 1
    int block_end = next;
    outer[n] += shift;
    for (std::size_t i = n; i-- > 0 && shift > 0;) {
      const int b = outer[i];
      if (b == next) {
        const auto len = static_cast<std::size_t>(block_end - b);
        std::memmove(inner + b + shift, inner + b, len * sizeof(int));
        std::memmove(value + b + shift, value + b, len * sizeof(double));
        --shift;
        inner[b + shift] = static_cast<int>(i);
        value[b + shift] = 1.0;
        block_end = b;
        out.deadlocks.push_back(i);
      }
      outer[i] = b + shift;
      next = b;
    }
    std::reverse(out.deadlocks.begin(), out.deadlocks.end());
  }
  matrix.resizeNonZeros(static_cast<Eigen::Index>(total + empty));
  return Route::done;
}

/// The general route, for rows in any order (and blank or comment lines anywhere): a counting
/// pass sizes every row, a filling pass puts each transition in its row's next free slot.
/// Costs one more pass and 4 bytes per state and chunk for the slots.
/// Long because its two passes and the sizing between them share the chunks' per-row counts, which
/// become each chunk's slots, and the matrix's raw arrays; an irregular file skips the sizing and
/// pass 2 only locates its error.
bool read_any_order(const TraHeader& h, std::size_t parallel_chunks, Reporter& r,
                    TraContents& out) {
  const std::size_t n = h.n;
  const TraShape shape{n, h.m, h.line};
  std::vector<Chunk> chunks = cut_chunks(h.body, parallel_chunks);
  const std::size_t nc = chunks.size();

  // Pass 1: count by the first field alone. A line whose source is not an index < n, or one
  // more line than the header declares, makes its chunk irregular: the file has an error,
  // which pass 2 then locates.
  FirstFailure irregular(nc);
  for_each_chunk(nc, [&](std::size_t k) {
    Chunk& c = chunks[k];
    c.rows.assign(n, 0);
    std::uint32_t* rows = c.rows.data();
    Lines lines(c.text);
    std::string_view line;
    std::size_t t = 0;
    while (lines.next(line)) {
      const char* b = line.data();
      const char* e = b + line.size();
      while (is_blank(*b)) ++b;  // Lines yields lines with a non-blank character
      std::size_t s = 0;
      auto [ptr, ec] = std::from_chars(b, e, s);
      if (ec != std::errc() || s >= n || ++t > h.m || ((t & 0xffff) == 0 && irregular.before(k))) {
        c.irregular = true;
        break;
      }
      ++rows[s];
    }
    c.transitions = t;
    c.lines = lines.number();
    if (c.irregular) irregular.fail(k);
  });
  std::size_t total = 0;
  bool regular = true;
  for (std::size_t k = 0; k < nc; ++k) {
    chunks[k].line_base = k == 0 ? h.line : chunks[k - 1].line_base + chunks[k - 1].lines;
    chunks[k].transitions_before = total;
    total += chunks[k].transitions;
    regular = regular && !chunks[k].irregular;
  }
  regular = regular && total == h.m;

  // The matrix, sized exactly: every row's count, or 1 for a deadlock's self-loop.
  TransitionMatrix& matrix = out.matrix;
  int* inner = nullptr;
  double* value = nullptr;
  if (regular) {
    std::uint64_t nnz = 0;
    for (std::size_t s = 0; s < n; ++s) {
      std::uint64_t c = 0;
      for (const auto& chunk : chunks) c += chunk.rows[s];
      nnz += c == 0 ? 1 : c;
    }
    if (nnz > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
      r.error(0, "the model is too large (more than 2^31-1 states or transitions)");
      return false;
    }
    matrix.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    matrix.resizeNonZeros(static_cast<Eigen::Index>(nnz));
    int* outer = matrix.outerIndexPtr();
    inner = matrix.innerIndexPtr();
    value = matrix.valuePtr();
    base::advise_huge_pages(inner, nnz * sizeof(int));
    base::advise_huge_pages(value, nnz * sizeof(double));
    // Each chunk's counts become its first free slot per row: chunk 0 fills a row from its
    // start, chunk 1 after chunk 0's transitions of that row (so a row keeps file order).
    std::uint32_t at = 0;
    for (std::size_t s = 0; s < n; ++s) {
      outer[s] = static_cast<int>(at);
      const std::uint32_t row = at;
      for (auto& chunk : chunks) {
        const std::uint32_t c = chunk.rows[s];
        chunk.rows[s] = at;
        at += c;
      }
      if (at == row) {  // no transition: PRISM's self-loop
        inner[at] = static_cast<int>(s);
        value[at] = 1.0;
        ++at;
        out.deadlocks.push_back(s);
      }
    }
    outer[n] = static_cast<int>(at);
  }

  // Pass 2: fill (or, for a file already known to be bad, find its first error).
  FirstFailure failed(nc);
  for_each_chunk(nc, [&](std::size_t k) {
    std::uint32_t* slots = regular ? chunks[k].rows.data() : nullptr;
    auto store = [&](std::size_t s, std::size_t t, double p) {
      if (slots != nullptr) {
        const std::uint32_t slot = slots[s]++;
        inner[slot] = static_cast<int>(t);
        value[slot] = p;
      }
      return true;
    };
    parse_chunk(chunks[k], shape, r.file, store, [&] { return failed.before(k); });
    if (!chunks[k].issues.empty()) failed.fail(k);
  });
  if (report_chunk_error(chunks, r)) return false;
  if (!regular) {
    // Every line is well-formed, so the count is what is wrong: the file ends early.
    r.error(chunks.back().line_base + chunks.back().lines,
            "the file ends after " + std::to_string(total) + " transitions, but the header (line " +
                std::to_string(h.line) + ") declares " + std::to_string(h.m) +
                " (truncated file?)");
    return false;
  }
  return true;
}

/// Reads the `.tra` straight into its CSR matrix, by the sorted route where the rows come in
/// source order (PRISM's files) and by the general route otherwise; then sorts and checks
/// each row in place. Peak memory: the matrix (12 bytes a transition, 4 a state) beside the
/// mapped file, plus 4 bytes per state and chunk on the general route. Files above
/// `parallel_bytes` are cut in two at a line boundary and both halves are read at once;
/// errors are those of a reading in file order.
bool read_tra(const MappedFile& file, const BuildOptions& options, std::size_t parallel_bytes,
              Reporter& r, TraContents& out) {
  TraHeader h;
  const bool limit_given = options.memory_limit > 0;
  if (!read_tra_header(file.text(), h, r, limit_given ? options.memory_limit : physical_memory(),
                       limit_given))
    return false;
  const std::size_t n = h.n;
  const std::size_t chunks =
      h.body.size() > parallel_bytes && std::thread::hardware_concurrency() >= 2 ? 2 : 1;
  switch (read_sorted(h, chunks, r, out)) {
    case Route::failed: return false;
    case Route::general:
      TransitionMatrix().swap(out.matrix);
      out.deadlocks.clear();
      if (!read_any_order(h, chunks, r, out)) return false;
      break;
    case Route::done: break;
  }
  out.num_states = n;

  // Rows: sorted, duplicates, sums; in two halves of the transitions where the file was big.
  TransitionMatrix& matrix = out.matrix;
  int* outer = matrix.outerIndexPtr();
  int* inner = matrix.innerIndexPtr();
  double* value = matrix.valuePtr();
  std::vector<RowCheck> checks(chunks);
  std::vector<std::size_t> bounds{0, n};
  if (chunks == 2) {
    const int half = outer[n] / 2;
    bounds.insert(bounds.begin() + 1,
                  static_cast<std::size_t>(std::upper_bound(outer, outer + n, half) - outer));
  }
  for_each_chunk(chunks, [&](std::size_t k) {
    check_rows(bounds[k], bounds[k + 1], outer, inner, value, options, checks[k]);
  });
  std::vector<std::size_t> problem_states;
  std::vector<std::string> problem_messages;
  for (auto& check : checks)
    for (auto& [state, message] : check.problems)
      if (problem_states.size() < 5) {
        problem_states.push_back(state);
        problem_messages.push_back(std::move(message));
      }
  if (!problem_states.empty()) {
    const auto lines_of = first_lines(h, problem_states);
    for (std::size_t k = 0; k < problem_states.size(); ++k)
      out.row_issues.push_back(
          {.message = std::move(problem_messages[k]), .file = r.file, .line = lines_of[k]});
    return true;
  }
  // Summed duplicates leave holes at the ends of their rows: close them.
  std::vector<std::pair<std::size_t, int>> shrunk;
  for (auto& check : checks) shrunk.insert(shrunk.end(), check.shrunk.begin(), check.shrunk.end());
  if (!shrunk.empty()) {
    int w = 0;
    int b = outer[0];
    std::size_t next = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const int e = outer[i + 1];
      int len = e - b;
      if (next < shrunk.size() && shrunk[next].first == i) len = shrunk[next++].second;
      if (w != b) {
        std::memmove(inner + w, inner + b, static_cast<std::size_t>(len) * sizeof(int));
        std::memmove(value + w, value + b, static_cast<std::size_t>(len) * sizeof(double));
      }
      outer[i] = w;
      w += len;
      b = e;
    }
    outer[n] = w;
    matrix.resizeNonZeros(w);
  }
  return true;
}

}  // namespace

std::optional<detail::LabHeader> detail::parse_lab_header(std::string_view text, std::size_t n,
                                                          double bytes_per_label, Reporter& r) {
  Lines lines(text);
  std::string_view line;
  if (!lines.next(line)) {
    r.error(0, "the file is empty; expected a header such as 0=\"init\" 1=\"deadlock\"");
    return std::nullopt;
  }
  LabHeader h;
  h.line = lines.number();
  h.body = text.size() - lines.rest().size();
  std::unordered_set<std::string> names;
  for (auto f = field(line); !f.empty(); f = field(line)) {
    auto eq = f.find('=');
    std::size_t index = 0;
    std::string_view name = eq == std::string_view::npos ? std::string_view{} : f.substr(eq + 1);
    if (eq == std::string_view::npos || !parse_number(f.substr(0, eq), index) || name.size() < 2 ||
        name.front() != '"' || name.back() != '"' ||
        !is_identifier(name.substr(1, name.size() - 2))) {
      r.error(h.line,
              "expected a label declaration INDEX=\"NAME\" (e.g. 0=\"init\"), found " + quote(f));
      return std::nullopt;
    }
    std::string label(name.substr(1, name.size() - 2));
    if (h.slot_of_index.count(index)) {
      r.error(h.line, "label index " + std::to_string(index) + " is declared twice");
      return std::nullopt;
    }
    if (!names.insert(label).second) {  // a set: a header may declare 10^5 labels
      r.error(h.line, "label \"" + label + "\" is declared twice");
      return std::nullopt;
    }
    if (static_cast<double>(h.names.size() + 1) * bytes_per_label >
        static_cast<double>(physical_memory())) {
      r.error(h.line,
              "the header declares more labels than fit in this machine's memory "
              "for " +
                  std::to_string(n) + " states (" + std::to_string(h.names.size() + 1) +
                  " so far)");
      return std::nullopt;
    }
    h.slot_of_index[index] = h.names.size();
    h.names.push_back(std::move(label));
  }
  return h;
}

bool detail::parse_lab_lines(std::string_view text, std::size_t lines_before, std::size_t n,
                             const LabHeader& h, Reporter& r, const LabLineSink& on_line) {
  Lines lines(text);
  std::string_view line;
  std::vector<std::size_t> slots;
  while (lines.next(line)) {
    const std::size_t ln = lines_before + lines.number();
    auto colon = line.find(':');
    std::size_t s = 0;
    auto head = line.substr(0, colon);
    while (!head.empty() && is_blank(head.front())) head.remove_prefix(1);
    while (!head.empty() && is_blank(head.back())) head.remove_suffix(1);
    if (colon == std::string_view::npos || !parse_number(head, s)) {
      r.error(ln, "expected 'STATE: LABEL_INDEX ...', found " + quote(line));
      return false;
    }
    if (s >= n) {
      r.error(ln, "state index " + std::to_string(s) + " out of range: the model has " +
                      std::to_string(n) + " states (0.." + std::to_string(n - 1) + ")");
      return false;
    }
    auto rest = line.substr(colon + 1);
    slots.clear();
    for (auto f = field(rest); !f.empty(); f = field(rest)) {
      std::size_t index = 0;
      if (!parse_number(f, index)) {
        r.error(ln, "expected a label index (a non-negative integer), found " + quote(f));
        return false;
      }
      auto it = h.slot_of_index.find(index);
      if (it == h.slot_of_index.end()) {
        r.error(ln, "label index " + std::to_string(index) +
                        " was never declared in the header (line " + std::to_string(h.line) + ")");
        return false;
      }
      slots.push_back(it->second);
    }
    on_line(s, slots);
  }
  return true;
}

std::optional<std::string> detail::lab_init_problem(const LabHeader& h, std::uint64_t init_states) {
  if (std::find(h.names.begin(), h.names.end(), "init") == h.names.end())
    return "the header does not declare the \"init\" label: the model has no initial states";
  if (init_states == 0)
    return "no state carries the \"init\" label: the model has no initial states";
  return std::nullopt;
}

std::optional<detail::ParsedLabels> detail::parse_lab(std::string_view text, std::size_t n,
                                                      Reporter& r) {
  auto h = parse_lab_header(text, n, static_cast<double>(n) / 8 + 16, r);
  if (!h) return std::nullopt;
  ParsedLabels labels;
  for (const auto& name : h->names) labels.emplace_back(name, StateSet(n, false));
  if (!parse_lab_lines(text.substr(h->body), h->line, n, *h, r,
                       [&](std::size_t s, const std::vector<std::size_t>& slots) {
                         for (auto slot : slots) labels[slot].second[s] = true;
                       }))
    return std::nullopt;
  std::uint64_t init_states = 0;
  for (const auto& [name, set] : labels)
    if (name == "init") init_states = count(set);
  if (auto problem = lab_init_problem(*h, init_states)) {
    r.error(h->line, *problem);
    return std::nullopt;
  }
  return labels;
}

namespace {
/// An optional '-', then digits only: an integer, whatever its size.
bool is_integer_text(std::string_view s) {
  if (!s.empty() && s.front() == '-') s.remove_prefix(1);
  return !s.empty() && std::all_of(s.begin(), s.end(),
                                   [](char c) { return static_cast<unsigned char>(c - '0') <= 9; });
}

std::string_view strip_blanks(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}
}  // namespace

std::optional<detail::StaHeader> detail::parse_sta_header(std::string_view text, Reporter& r) {
  Lines lines(text);
  std::string_view line;
  if (!lines.next(line)) {
    r.error(0, "the file is empty; expected a header naming the variables, e.g. (x,y)");
    return std::nullopt;
  }
  StaHeader h;
  h.line = lines.number();
  h.body = text.size() - lines.rest().size();
  const std::string_view raw = line;
  line = strip_blanks(line);
  if (line.size() < 2 || line.front() != '(' || line.back() != ')') {
    r.error(h.line, "expected a header naming the variables in parentheses, e.g. (x,y), found " +
                        quote(line));
    return std::nullopt;
  }
  auto inner = line.substr(1, line.size() - 2);
  while (true) {
    auto comma = inner.find(',');
    auto name = strip_blanks(inner.substr(0, comma));
    if (!is_identifier(name)) {
      r.error(h.line, "expected a variable name, found " + quote(name));
      return std::nullopt;
    }
    const auto column = [&](std::string_view part) {
      return code_point_column(raw, static_cast<std::size_t>(part.data() - raw.data()) + 1);
    };
    if (auto first = std::find(h.names.begin(), h.names.end(), name); first != h.names.end()) {
      const auto at = static_cast<std::size_t>(first - h.names.begin());
      r.error_at(h.line, column(name), name.size(), raw,
                 "variable " + std::string(name) +
                     " is named twice in the header (first at column " +
                     std::to_string(h.columns[at]) + ")");
      return std::nullopt;
    }
    h.names.emplace_back(name);
    h.columns.push_back(column(name));
    if (comma == std::string_view::npos) break;
    inner.remove_prefix(comma + 1);
  }
  return h;
}

detail::StaLine detail::parse_sta_line(std::string_view line, std::size_t n, const StaHeader& h) {
  StaLine out;
  const std::size_t k = h.names.size();
  auto fail = [&](std::size_t order, std::string message) {
    out.error = std::move(message);
    out.error_order = order;
    return out;
  };
  auto colon = line.find(':');
  if (colon == std::string_view::npos ||
      !parse_number(strip_blanks(line.substr(0, colon)), out.state))
    return fail(0, "expected 'STATE:(VALUE,...)', found " + quote(line));
  if (out.state >= n)
    return fail(0, "state index " + std::to_string(out.state) + " out of range: the model has " +
                       std::to_string(n) + " states (0.." + std::to_string(n - 1) + ")");
  out.has_state = true;
  auto tuple = strip_blanks(line.substr(colon + 1));
  if (tuple.size() < 2 || tuple.front() != '(' || tuple.back() != ')')
    return fail(1, "expected the values in parentheses, e.g. (1,2), found " + quote(tuple));
  tuple = tuple.substr(1, tuple.size() - 2);
  for (std::size_t v = 0; v < k; ++v) {
    auto comma = tuple.find(',');
    if ((comma == std::string_view::npos) != (v + 1 == k))
      return fail(sta_value_order(v), "expected " + std::to_string(k) +
                                          " values, as the header (line " + std::to_string(h.line) +
                                          ") names");
    auto tok = strip_blanks(tuple.substr(0, comma));
    tuple.remove_prefix(comma == std::string_view::npos ? tuple.size() : comma + 1);
    double value = 0;
    std::int64_t iv = 0;
    StaKind kind;
    if (tok == "true" || tok == "false") {
      kind = StaKind::boolean;
      value = tok == "true" ? 1.0 : 0.0;
    } else if (parse_number(tok, iv)) {
      kind = StaKind::integer;
      value = static_cast<double>(iv);
    } else if (is_integer_text(tok)) {
      return fail(sta_value_order(v), "integer " + std::string(tok) + " for variable " +
                                          h.names[v] +
                                          " is outside the 64-bit range [-2^63, 2^63-1]");
    } else if (parse_number(tok, value) && std::isfinite(value)) {
      kind = StaKind::real;
    } else {
      return fail(sta_value_order(v),
                  "expected a value (integer, number, true or false) for variable " + h.names[v] +
                      ", found " + quote(tok));
    }
    out.values.push_back(value);
    out.integers.push_back(kind == StaKind::integer ? iv : 0);
    out.kinds.push_back(kind);
  }
  return out;
}

std::string detail::sta_listed_twice_message(std::size_t state) {
  return "state " + std::to_string(state) + " is listed twice";
}

std::string detail::sta_mixed_message(const std::string& variable) {
  return "variable " + variable + " mixes boolean and numeric values";
}

std::string detail::sta_missing_message(std::size_t listed, std::size_t n, std::size_t missing) {
  return "the file lists " + std::to_string(listed) + " of the model's " + std::to_string(n) +
         " states; state " + std::to_string(missing) + " has no values";
}

// The serial reader: the lines in file order, each checked as parse_sta_line checks it, then
// against the lines before it (a state listed twice, a column's booleans and numbers mixed),
// failing with one Reporter error at the line at fault.
std::optional<std::vector<StateVariable>> detail::parse_sta(std::string_view text, std::size_t n,
                                                            Reporter& r) {
  auto h = parse_sta_header(text, r);
  if (!h) return std::nullopt;
  const std::size_t k = h->names.size();
  std::vector<StateVariable> vars;
  for (const auto& name : h->names)
    vars.push_back({name, StateVariable::Type::integer, std::vector<double>(n, 0.0),
                    std::vector<std::int64_t>(n, 0)});
  std::vector<std::optional<StaKind>> kind(k);  // the column's first value's kind; real wins
  std::vector<bool> seen(n, false);
  std::size_t seen_count = 0;
  Lines lines(text.substr(h->body));
  const std::size_t before = h->line;
  std::string_view line;
  while (lines.next(line)) {
    const std::size_t ln = before + lines.number();
    auto parsed = parse_sta_line(line, n, *h);
    if (!parsed.has_state) {
      r.error(ln, *parsed.error);
      return std::nullopt;
    }
    if (seen[parsed.state]) {
      r.error(ln, sta_listed_twice_message(parsed.state));
      return std::nullopt;
    }
    for (std::size_t v = 0; v < parsed.kinds.size(); ++v) {
      const auto kv = parsed.kinds[v];
      if (!kind[v] || (*kind[v] == StaKind::integer && kv == StaKind::real)) {
        kind[v] = kv;
      } else if ((*kind[v] == StaKind::boolean) != (kv == StaKind::boolean)) {
        r.error(ln, sta_mixed_message(vars[v].name));
        return std::nullopt;
      }
      vars[v].values[parsed.state] = parsed.values[v];
      vars[v].integers[parsed.state] = parsed.integers[v];
    }
    if (parsed.error) {
      r.error(ln, *parsed.error);
      return std::nullopt;
    }
    seen[parsed.state] = true;
    ++seen_count;
  }
  if (seen_count != n) {
    auto missing = std::find(seen.begin(), seen.end(), false) - seen.begin();
    r.error(before + lines.number(),
            sta_missing_message(seen_count, n, static_cast<std::size_t>(missing)));
    return std::nullopt;
  }
  for (std::size_t v = 0; v < k; ++v) {
    vars[v].type = kind[v] == StaKind::real      ? StateVariable::Type::real
                   : kind[v] == StaKind::boolean ? StateVariable::Type::boolean
                                                 : StateVariable::Type::integer;
    if (vars[v].type != StateVariable::Type::integer)
      std::vector<std::int64_t>().swap(vars[v].integers);
  }
  return vars;
}

namespace {

void read_lab(std::string_view text, DtmcBuilder& builder, Reporter& r) {
  if (auto labels = detail::parse_lab(text, builder.num_states(), r))
    for (auto& [name, set] : *labels) builder.set_label(name, std::move(set));
}

void read_sta(std::string_view text, DtmcBuilder& builder, Reporter& r) {
  if (auto vars = detail::parse_sta(text, builder.num_states(), r))
    for (auto& v : *vars) builder.add_variable(std::move(v));
}

std::string display(const std::filesystem::path& p) { return p.string(); }

/// Warns where a model reads `model.srew` while a `model1.srew` lies beside it too (the same for
/// `.trew`): sibling_paths takes the first and ignores the numbered ones, which a user who
/// exported several structures by hand may have meant.
void warn_ignored_reward_siblings(const ExplicitPaths& paths, std::vector<FileIssue>& issues) {
  for (auto [ext, list] :
       {std::pair{".srew", &paths.state_rewards}, std::pair{".trew", &paths.transition_rewards}}) {
    auto plain = paths.tra;
    plain.replace_extension(ext);
    if (list->size() != 1 || list->front() != plain) continue;
    const auto numbered = paths.tra.parent_path() / (paths.tra.stem().string() + "1" + ext);
    std::error_code ec;
    if (!std::filesystem::exists(numbered, ec)) continue;
    issues.push_back({.severity = Severity::warning,
                      .message = "not read: " + plain.string() + " is the model's " +
                                 (std::string(ext) == ".srew" ? "state" : "transition") +
                                 " reward file, and a numbered file is read only where there is "
                                 "none (PRISM exports one or the other); give the reward files "
                                 "explicitly to read " +
                                 numbered.filename().string(),
                      .file = numbered.string()});
  }
}

}  // namespace

LoadResult load_prism_explicit(const ExplicitPaths& paths, const BuildOptions& options) {
  return detail::load_prism_explicit(paths, options, detail::kParallelParseBytes);
}

LoadResult detail::load_prism_explicit(const ExplicitPaths& paths, const BuildOptions& options,
                                       std::size_t parallel_bytes) {
  LoadResult result;
  const std::string tra_file = display(paths.tra);
  TraContents tra;
  {
    Reporter r{tra_file, result.issues};
    MappedFile file;
    if (auto err = file.open(
            paths.tra, MappedFile::Access::sequential,
            detail::model_read_limits(options.memory_limit, &detail::can_start_numbers))) {
      r.error(0, *err);
      return result;
    }
    if (!read_tra(file, options, parallel_bytes, r, tra)) return result;
  }
  DtmcBuilder builder(tra.num_states);
  for (auto [path, reader, can_start] :
       {std::tuple{paths.lab, &read_lab, &detail::can_start_numbers},
        std::tuple{paths.sta, &read_sta, &detail::can_start_sta}}) {
    if (!path) continue;
    Reporter r{display(*path), result.issues};
    MappedFile file;
    if (auto err = file.open(
            *path, MappedFile::Access::sequential,
            detail::model_read_limits(
                options.memory_limit, can_start,
                std::find(paths.found.begin(), paths.found.end(), *path) != paths.found.end()))) {
      r.error(0, *err);
      return result;
    }
    reader(file.text(), builder, r);
    if (r.failed) return result;
  }
  if (!tra.row_issues.empty()) {
    for (auto& issue : tra.row_issues) result.issues.push_back(std::move(issue));
    return result;
  }
  std::vector<BuildProblem> problems;
  auto model =
      std::move(builder).build_from_csr(std::move(tra.matrix), std::move(tra.deadlocks), problems);
  for (const auto& p : problems)
    result.issues.push_back({.message = p.message, .file = tra_file, .state = p.state});
  if (!model) return result;
  detail::warn_fixed_deadlocks(*model, tra_file, result.issues);
  warn_ignored_reward_siblings(paths, result.issues);
  if (!detail::attach_reward_files(paths.state_rewards, paths.transition_rewards, *model,
                                   result.issues, paths.found))
    return result;
  result.model = std::move(model);
  return result;
}

namespace {

void append_double(std::string& out, double x) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip form
  out.append(buf, ptr);
}

void append_value(std::string& out, const StateVariable& v, std::size_t s) {
  double x = v.values[s];
  switch (v.type) {
    case StateVariable::Type::boolean: out += x != 0.0 ? "true" : "false"; break;
    case StateVariable::Type::integer:
      // Exact: above 2^53 the double is not the value the file gave.
      out += s < v.integers.size() ? std::to_string(v.integers[s])
                                   : std::to_string(static_cast<std::int64_t>(x));
      break;
    case StateVariable::Type::real: append_double(out, x); break;
  }
}

std::optional<std::string> write_file(const std::filesystem::path& path, const std::string& data) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return "cannot write " + path.string() + ": " + std::strerror(errno);
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
  out.close();
  if (!out) return "cannot write " + path.string() + ": " + std::strerror(errno);
  return std::nullopt;
}

/// The reward structures as PRISM exports them (see models/detail/prism_rewards.hpp).
std::optional<std::string> write_rewards(const Dtmc& model, const std::filesystem::path& dir,
                                         const std::string& stem) {
  const auto& structures = model.rewards();
  const auto& P = model.transitions();
  for (std::size_t k = 0; k < structures.size(); ++k) {
    const auto& r = structures[k];
    const std::string base = stem + (structures.size() == 1 ? "" : std::to_string(k + 1));
    const std::string head =
        "# Reward structure" + (r.name.empty() ? std::string() : " \"" + r.name + "\"") + "\n";
    std::string body;
    std::size_t entries = 0;
    for (std::size_t s = 0; s < r.state.size(); ++s) {
      if (r.state[s] == 0.0) continue;
      body += std::to_string(s);
      body += ' ';
      append_double(body, r.state[s]);
      body += '\n';
      ++entries;
    }
    std::string out = head + "# State rewards\n" + std::to_string(model.num_states()) + " " +
                      std::to_string(entries) + "\n" + body;
    if (auto err = write_file(dir / (base + ".srew"), out)) return err;
    body.clear();
    entries = 0;
    for (Eigen::Index i = 0; i < P.outerSize() && !r.transition.empty(); ++i) {
      for (int k2 = P.outerIndexPtr()[i]; k2 < P.outerIndexPtr()[i + 1]; ++k2) {
        const double x = r.transition[static_cast<std::size_t>(k2)];
        if (x == 0.0) continue;
        body += std::to_string(i);
        body += ' ';
        body += std::to_string(P.innerIndexPtr()[k2]);
        body += ' ';
        append_double(body, x);
        body += '\n';
        ++entries;
      }
    }
    out = head + "# Transition rewards\n" + std::to_string(model.num_states()) + " " +
          std::to_string(entries) + "\n" + body;
    if (auto err = write_file(dir / (base + ".trew"), out)) return err;
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> save_prism_explicit(const Dtmc& model, const std::filesystem::path& dir,
                                               const std::string& stem) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return "cannot create directory " + dir.string() + ": " + ec.message();
  const auto& P = model.transitions();
  std::string out = "# Transitions (DTMC)\n";
  out += std::to_string(model.num_states()) + " " + std::to_string(model.num_transitions()) + "\n";
  out.reserve(out.size() + model.num_transitions() * 28);
  for (Eigen::Index i = 0; i < P.outerSize(); ++i) {
    for (TransitionMatrix::InnerIterator it(P, i); it; ++it) {
      out += std::to_string(i);
      out += ' ';
      out += std::to_string(it.col());
      out += ' ';
      append_double(out, it.value());
      out += '\n';
    }
  }
  if (auto err = write_file(dir / (stem + ".tra"), out)) return err;

  out = "# Labels\n";
  const auto& labels = model.labels();
  for (std::size_t k = 0; k < labels.size(); ++k) {
    if (k) out += ' ';
    out += std::to_string(k);
    out += "=\"";
    out += labels[k].first;
    out += '"';
  }
  out += '\n';
  for (std::size_t s = 0; s < model.num_states(); ++s) {
    bool any = false;
    for (std::size_t k = 0; k < labels.size(); ++k) {
      if (!labels[k].second[s]) continue;
      if (!any) {
        out += std::to_string(s);
        out += ':';
      }
      any = true;
      out += ' ';
      out += std::to_string(k);
    }
    if (any) out += '\n';
  }
  if (auto err = write_file(dir / (stem + ".lab"), out)) return err;
  if (auto err = write_rewards(model, dir, stem)) return err;

  const auto& vars = model.variables();
  if (vars.empty()) return std::nullopt;
  out = "# States\n(";
  for (std::size_t v = 0; v < vars.size(); ++v) {
    if (v) out += ',';
    out += vars[v].name;
  }
  out += ")\n";
  for (std::size_t s = 0; s < model.num_states(); ++s) {
    out += std::to_string(s);
    out += ":(";
    for (std::size_t v = 0; v < vars.size(); ++v) {
      if (v) out += ',';
      append_value(out, vars[v], s);
    }
    out += ")\n";
  }
  return write_file(dir / (stem + ".sta"), out);
}

}  // namespace hrisk::models
