#include "abstraction/load_trajectories.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>

#include <fmt/format.h>

#include "abstraction/detail/sha256.hpp"
#include "base/mapped_file.hpp"

namespace hrisk::abstraction {

namespace {

constexpr std::size_t kMaxErrors = 20;

struct Row {
  double time = 0.0;  // frame (ETH/UCY) or seconds (CSV)
  std::string id;
  double x = 0.0;
  double y = 0.0;
  std::size_t line = 0;
};

struct ParsedFile {
  std::string name;
  TrajectoryFormat format = TrajectoryFormat::ethucy;
  // Tracks in order of first appearance, rows in file order.
  std::vector<std::pair<std::string, std::vector<Row>>> tracks;
  std::size_t rows = 0;
};

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

std::vector<std::string> split_whitespace(std::string_view s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i > b) out.emplace_back(s.substr(b, i - b));
  }
  return out;
}

std::vector<std::string> split_commas(std::string_view s) {
  std::vector<std::string> out;
  std::size_t b = 0;
  while (true) {
    const auto e = s.find(',', b);
    out.push_back(trim(s.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b)));
    if (e == std::string_view::npos) break;
    b = e + 1;
  }
  return out;
}

bool is_csv_header(const std::string& line) {
  std::string lower;
  for (char c : line)
    if (c != ' ' && c != '\t' && c != '\r') lower += static_cast<char>(std::tolower(c));
  return lower == "t,id,x,y";
}

class Parser {
 public:
  Parser(std::string name, std::vector<InputError>& errors)
      : errors_(errors), errors_before_(errors.size()) {
    file_.name = std::move(name);
  }

  bool full() const { return errors_.size() >= kMaxErrors; }

  void error(std::size_t line, std::string message) {
    if (!full()) errors_.push_back(input_error(file_.name, line, std::move(message)));
  }

  // Parses field `index` (1-based, for messages) named `what` as a finite double.
  bool number(const std::string& text, std::size_t line, int index, const char* what, double& out) {
    const char* b = text.data();
    const char* e = b + text.size();
    auto [ptr, ec] = std::from_chars(b, e, out);
    if (ec != std::errc() || ptr != e) {
      error(line, fmt::format("field {} ({}) is not a number: '{}'", index, what, text));
      return false;
    }
    if (!std::isfinite(out)) {
      error(line, fmt::format("field {} ({}) is not finite: '{}'", index, what, text));
      return false;
    }
    return true;
  }

  ParsedFile parse(const std::string& text, TrajectoryFormat format) {
    std::istringstream in(text);
    std::string line;
    std::size_t line_no = 0;
    bool first = true;
    std::map<std::string, std::size_t> index_of;
    while (std::getline(in, line) && !full()) {
      ++line_no;
      const std::string t = trim(line);
      if (t.empty() || t[0] == '#') continue;
      if (first) {
        first = false;
        if (format == TrajectoryFormat::automatic)
          format = is_csv_header(t) ? TrajectoryFormat::csv : TrajectoryFormat::ethucy;
        file_.format = format;
        if (format == TrajectoryFormat::csv) {
          if (!is_csv_header(t)) {
            // Without the header the rest cannot be read as CSV: one error, not one per row.
            error(line_no, fmt::format("expected the CSV header 't,id,x,y', found '{}'", t));
            break;
          }
          continue;
        }
      }
      const bool csv = format == TrajectoryFormat::csv;
      const std::vector<std::string> f = csv ? split_commas(t) : split_whitespace(t);
      if (f.size() != 4) {
        error(line_no, fmt::format("expected 4 fields ({}), found {}",
                                   csv ? "t,id,x,y" : "frame id x y", f.size()));
        continue;
      }
      Row r;
      r.line = line_no;
      r.id = f[1];
      const bool ok = number(f[0], line_no, 1, csv ? "t" : "frame", r.time) &&
                      number(f[2], line_no, 3, "x", r.x) && number(f[3], line_no, 4, "y", r.y);
      if (!ok) continue;
      if (r.id.empty()) {
        error(line_no, "field 2 (id) is empty");
        continue;
      }
      auto [it, inserted] = index_of.emplace(r.id, file_.tracks.size());
      if (inserted) file_.tracks.push_back({r.id, {}});
      file_.tracks[it->second].second.push_back(r);
      ++file_.rows;
    }
    if (file_.rows == 0 && errors_.size() == errors_before_)
      error(0, first ? "empty file: no trajectory samples" : "no trajectory samples");
    return std::move(file_);
  }

 private:
  ParsedFile file_;
  std::vector<InputError>& errors_;
  std::size_t errors_before_;
};

// The most common positive difference between consecutive times within tracks.
double most_common_step(const ParsedFile& f) {
  std::map<long long, std::size_t> counts;  // keyed on microsteps to merge rounding noise
  for (const auto& [id, rows] : f.tracks)
    for (std::size_t i = 1; i < rows.size(); ++i) {
      const double d = rows[i].time - rows[i - 1].time;
      if (d > 0) ++counts[std::llround(d * 1e6)];
    }
  if (counts.empty()) return 0.0;
  const auto best = std::max_element(counts.begin(), counts.end(),
                                     [](auto& a, auto& b) { return a.second < b.second; });
  return static_cast<double>(best->first) * 1e-6;
}

// Checks time order within each track and cuts it at gaps; `step` is in the file's time unit,
// `seconds_per_unit` converts to seconds.
void make_tracks(const ParsedFile& f, double step, double seconds_per_unit,
                 std::vector<InputError>& errors, TrajectorySet& set) {
  auto error = [&](std::size_t line, std::string m) {
    if (errors.size() < kMaxErrors) errors.push_back(input_error(f.name, line, std::move(m)));
  };
  const char* unit = f.format == TrajectoryFormat::csv ? "t=" : "frame ";
  for (const auto& [id, rows] : f.tracks) {
    if (rows.size() == 1) {
      error(rows[0].line,
            fmt::format("track {} has a single sample; a velocity needs at least two", id));
      continue;
    }
    Track current{f.name, id, 0, {}};
    auto flush = [&] {
      if (current.samples.size() >= 2)
        set.tracks.push_back(current);
      else if (!current.samples.empty())
        ++set.dropped_segments;
      current.samples.clear();
      ++current.segment;
    };
    bool bad = false;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      if (i > 0) {
        const Row& p = rows[i - 1];
        const double d = r.time - p.time;
        if (d == 0.0) {
          error(r.line, fmt::format("duplicate timestamp {}{} in track {} (also on line {})", unit,
                                    r.time, id, p.line));
          bad = true;
          break;
        }
        if (d < 0.0) {
          error(r.line, fmt::format("time goes backwards in track {}: {}{} after {}{} (line {})",
                                    id, unit, r.time, unit, p.time, p.line));
          bad = true;
          break;
        }
        if (d < 0.5 * step) {
          error(r.line, fmt::format("irregular sampling in track {}: step {:.12g} after line {}, "
                                    "expected {:.12g}",
                                    id, d, p.line, step));
          bad = true;
          break;
        }
        if (d > 1.5 * step) {
          flush();
          ++set.gaps;
        }
      }
      current.samples.push_back({r.time * seconds_per_unit, r.x, r.y, r.line});
    }
    if (!bad) flush();
  }
}

}  // namespace

InputError input_error(std::string file, std::size_t line, std::string message) {
  return {.message = std::move(message), .file = std::move(file), .line = line};
}

std::string format_error(const InputError& e) { return headline(e); }

const char* format_name(TrajectoryFormat f) {
  switch (f) {
    case TrajectoryFormat::csv: return "csv";
    case TrajectoryFormat::ethucy: return "ethucy";
    case TrajectoryFormat::automatic: break;
  }
  return "auto";
}

namespace {

void load_one(const std::string& name, const std::string& text, const LoadOptions& options,
              LoadResult& result) {
  const std::size_t errors_before = result.errors.size();
  Parser parser(name, result.errors);
  ParsedFile f = parser.parse(text, options.format);
  LoadedFile info{name, f.format, detail::sha256_hex(text), f.rows, f.tracks.size()};
  if (result.errors.size() > errors_before) return;
  const double step = most_common_step(f);
  if (step <= 0.0) {
    // Only single-sample tracks: make_tracks reports them.
    make_tracks(f, 1.0, 1.0, result.errors, result.set);
    return;
  }
  double seconds_per_unit = 1.0;
  double dt = step;
  if (f.format == TrajectoryFormat::ethucy) {
    dt = options.dt.value_or(0.4);
    seconds_per_unit = dt / step;
  } else if (options.dt) {
    if (std::abs(*options.dt - step) > 1e-3 * step)
      result.errors.push_back(input_error(
          name, 0,
          fmt::format("--dt {:.12g} s does not match the data's time step {:.12g} s (use "
                      "--resample to "
                      "change the step)",
                      *options.dt, step)));
    dt = *options.dt;
  }
  if (result.set.dt > 0.0 && std::abs(result.set.dt - dt) > 1e-6 * dt) {
    result.errors.push_back(input_error(
        name, 0,
        fmt::format("time step {:.12g} s differs from the {:.12g} s of the files before "
                    "it",
                    dt, result.set.dt)));
    return;
  }
  result.set.dt = dt;
  make_tracks(f, step, seconds_per_unit, result.errors, result.set);
  result.set.files.push_back(info);
}

}  // namespace

LoadResult load_trajectories_text(const std::string& name, const std::string& text,
                                  const LoadOptions& options) {
  LoadResult result;
  load_one(name, text, options, result);
  return result;
}

LoadResult load_trajectories(const std::vector<std::string>& paths, const LoadOptions& options) {
  LoadResult result;
  if (options.dt && !(*options.dt > 0.0 && std::isfinite(*options.dt))) {
    result.errors.push_back(input_error("--dt", 0, "the sampling time must be > 0"));
    return result;
  }
  // ETH/UCY's largest file is ~100 KB and a day of a tracker at 25 Hz a few hundred MB.
  constexpr std::size_t kMaxTrajectoryBytes = std::size_t{1} << 30;
  for (const std::string& path : paths) {
    base::MappedFile file;
    if (auto err = file.open(path, base::MappedFile::Access::sequential,
                             {.max_bytes = kMaxTrajectoryBytes})) {
      result.errors.push_back(
          input_error(path, 0, err->starts_with("cannot open") ? "cannot open the file" : *err));
      continue;
    }
    load_one(path, std::string(file.text()), options, result);
    if (result.errors.size() >= kMaxErrors) break;
  }
  return result;
}

}  // namespace hrisk::abstraction
