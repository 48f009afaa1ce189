// hrisk simulate: working days of a robot cell — the hrisk predictor against a proximity sensor
// and ISO/TS 15066 speed and separation monitoring, every policy's knob swept, on paired days,
// compared at matched safety (issues 7 and 12). The study is sim::run_study; this file parses
// the options, gathers the operators' paths and writes the outputs (docs/simulate-output.md).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "abstraction/abstraction_file.hpp"
#include "abstraction/detail/sha256.hpp"
#include "abstraction/load_trajectories.hpp"
#include "abstraction/motion_model_file.hpp"
#include "abstraction/motion_model_fit.hpp"
#include "cli/cell_setup.hpp"
#include "cli/cli_options.hpp"
#include "cli/commands.hpp"
#include "cli/scripts.hpp"
#include "sim/baselines.hpp"
#include "sim/matched.hpp"
#include "sim/operators.hpp"
#include "sim/study.hpp"
#include "sim/working_day.hpp"

namespace hrisk::cli {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

struct SimulateCommand {
  std::string scenario, abstraction, out;
  double hours = 8;
  std::size_t days = 1;
  std::vector<double> thresholds{0.001, 0.01, 0.05, 0.1};
  std::vector<double> fast_shares;
  std::vector<double> proximity_ranges;   // empty: factors of the reference range
  std::optional<double> max_human_speed;  // reference range = v T_stop instead of the quantile
  double proximity_quantile = 0.999;
  std::vector<double> ssm_speeds{0.4, 0.8, 1.2, 1.6, 2.0};
  std::uint64_t seed = 1;
  std::vector<std::string> trajectories;
  std::string model, predictor_model;
  double arrivals_per_hour = 30;
  double approach_radius = 1.8;
  std::optional<double> entry_distance;
  double min_path_length = 2.0;
  std::size_t model_paths = 200;
  double model_path_duration = 40;
  double model_start_speed = 1.2;
  std::optional<double> braking_time;
  std::size_t resume_after = 1;
  int substeps = 10;
  unsigned threads = 0;
  std::size_t bootstrap = 2000;
  bool no_plot = false;
  std::string command_line;
};

// Bounds of the options. A day is at most 24 h; the days, settings and shares multiply the
// simulated steps (every prediction's latency is kept), so the days are bounded too.
constexpr double kMaxHours = 24;
constexpr std::size_t kMaxDays = 1000;
constexpr double kMaxBootstrapDraws = 1e8;  // replicates x days, 8 bytes each
constexpr double kMaxSpeed = 100;           // m/s
constexpr double kMaxDistance = 1000;       // m

/// The default sweep of the sensor's range, as factors of the reference range.
constexpr double kRangeFactors[] = {0.25, 0.5, 0.75, 1.0, 1.25, 1.5};

double quantile(std::vector<float> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(
      static_cast<double>(v.size() - 1), std::floor(q * static_cast<double>(v.size() - 1) + 0.5)));
  return v[i];
}

/// A number for a CSV cell: empty when not finite.
std::string num(double x, const char* f = "{:.6g}") {
  return std::isfinite(x) ? fmt::format(fmt::runtime(f), x) : std::string();
}
/// A number for JSON: null when not finite.
Json jnum(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }
Json jinterval(const sim::Interval& i) { return Json::array({jnum(i.low), jnum(i.high)}); }

/// A progress bar on stderr, redrawn at most once per percent.
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled) {}
  void add(std::size_t n, std::size_t total) {
    if (!enabled_) return;
    const std::size_t d = done_ += n;
    const int pct = total ? static_cast<int>(100 * d / total) : 100;
    if (pct == shown_.load()) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (pct == shown_) return;
    shown_ = pct;
    const int w = 40, fill = pct * w / 100;
    std::fprintf(stderr, "\rsimulating [%.*s%*s] %3d%%", fill,
                 "========================================", w - fill, "", pct);
    std::fflush(stderr);
  }
  void finish() {
    if (enabled_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  std::atomic<std::size_t> done_{0};
  std::atomic<int> shown_{-1};
  std::mutex mutex_;
};

/// A file's path and SHA-256 for the provenance record.
struct FileRecord {
  std::string path, sha256;
};

std::optional<std::string> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The operators' paths and where they came from.
struct Operators {
  std::vector<sim::SourcePath> paths;
  std::vector<FileRecord> track_files;
  std::optional<FileRecord> model_file;
  std::string model_checksum;          // motion_model_checksum of the --model operators
  std::set<std::string> model_inputs;  // SHA-256 of the files the --model was fitted on
};

std::optional<Operators> load_operators(const SimulateCommand& o, const models::Scenario& sc) {
  Operators ops;
  if (!o.trajectories.empty()) {
    auto loaded = abstraction::load_trajectories(o.trajectories, {});
    if (!loaded.errors.empty()) {
      for (const auto& e : loaded.errors) std::cerr << abstraction::format_error(e) << "\n";
      return std::nullopt;
    }
    for (const auto& f : loaded.set.files) ops.track_files.push_back({f.path, f.sha256});
    ops.paths = sim::recorded_paths(loaded.set.tracks, loaded.set.dt, sc.dt, o.min_path_length);
  }
  if (!o.model.empty()) {
    auto m = abstraction::load_motion_model(o.model);
    if (!m.model) {
      std::cerr << m.error << "\n";
      return std::nullopt;
    }
    const auto params = abstraction::to_parameters(m.model->fit, abstraction::PdfChoice::selected);
    ops.model_file =
        FileRecord{o.model, abstraction::detail::sha256_hex(read_file(o.model).value_or(""))};
    ops.model_checksum = abstraction::motion_model_checksum(params);
    for (const auto& f : m.model->inputs) ops.model_inputs.insert(f.sha256);
    const models::HumanMotionModel model(params);
    for (auto& p : sim::model_paths(model, sc.dt, o.model_paths, o.model_path_duration,
                                    o.model_start_speed, o.seed))
      if (sim::path_length(p.points) >= o.min_path_length) ops.paths.push_back(std::move(p));
  }
  if (ops.paths.empty()) {
    std::cerr << fmt::format(
        "hrisk simulate: error: no path of at least {} m among the trajectories\n",
        o.min_path_length);
    return std::nullopt;
  }
  return ops;
}

/// Whether the operators are held out from the predictor's motion model (--predictor-model):
/// no operator track file is among the model's training files (by SHA-256), and operators
/// simulated from a model (--model) come from another model fitted on other files. Null
/// without --predictor-model. Returns false on a model that does not load or does not match
/// the abstraction (error printed).
bool provenance(const SimulateCommand& o, const CellSetup& cell, const Operators& ops, Json& out) {
  out["operator_tracks"] = Json::array();
  for (const auto& f : ops.track_files)
    out["operator_tracks"].push_back({{"path", f.path}, {"sha256", f.sha256}});
  out["operator_model"] =
      ops.model_file ? Json{{"path", ops.model_file->path}, {"sha256", ops.model_file->sha256}}
                     : Json(nullptr);
  out["abstraction_motion_model_checksum"] = cell.abstraction.motion_model_checksum();
  if (o.predictor_model.empty()) {
    out["predictor_model"] = nullptr;
    out["held_out"] = nullptr;
    out["held_out_reason"] = "unknown: give --predictor-model (the abstraction's motion model)";
    return true;
  }
  auto m = abstraction::load_motion_model(o.predictor_model);
  if (!m.model) {
    std::cerr << m.error << "\n";
    return false;
  }
  bool matches = false;
  for (auto choice : {abstraction::PdfChoice::selected, abstraction::PdfChoice::gaussian,
                      abstraction::PdfChoice::kernels})
    matches = matches || !abstraction::check_motion_model(
                             cell.abstraction, abstraction::to_parameters(m.model->fit, choice),
                             o.abstraction, o.predictor_model);
  if (!matches) {
    std::cerr << fmt::format(
        "hrisk simulate: error: {} was not built from {} (--predictor-model)\n", o.abstraction,
        o.predictor_model);
    return false;
  }
  std::set<std::string> training;
  Json inputs = Json::array();
  for (const auto& f : m.model->inputs) {
    training.insert(f.sha256);
    inputs.push_back({{"path", f.path}, {"sha256", f.sha256}});
  }
  out["predictor_model"] = {{"path", o.predictor_model}, {"training_files", inputs}};
  std::vector<std::string> shared;
  for (const auto& f : ops.track_files)
    if (training.count(f.sha256)) shared.push_back(f.path);
  bool own_model = false;
  if (ops.model_file) {
    own_model = ops.model_checksum == cell.abstraction.motion_model_checksum();
    for (const auto& h : ops.model_inputs) own_model = own_model || training.count(h) > 0;
  }
  out["held_out"] = shared.empty() && !own_model;
  out["held_out_reason"] =
      !shared.empty() ? fmt::format("operator tracks in the model's training files: {}",
                                    fmt::join(shared, ", "))
      : own_model     ? "operators simulated from the predictor's model or one fitted on its files"
                      : "no operator track among the model's training files";
  return true;
}

/// The sweeps and the policy settings.
struct Sweeps {
  double reference_range = 0;  // the paper's range
  std::string range_rule;
  std::vector<double> ranges;
  std::vector<sim::PolicySetting> settings;
};

Sweeps make_sweeps(const SimulateCommand& o, const models::Scenario& sc, const Operators& ops) {
  Sweeps s;
  if (o.max_human_speed) {
    s.reference_range = sim::proximity_sensor_range(*o.max_human_speed, sc.stop_time);
    s.range_rule = fmt::format("{} m/s × T_stop", *o.max_human_speed);
  } else {
    s.reference_range =
        sim::covered_distance_quantile(ops.paths, sc.dt, sc.stop_time, o.proximity_quantile);
    s.range_rule = fmt::format("quantile {} of the distance covered in T_stop = {} s",
                               o.proximity_quantile, sc.stop_time);
  }
  s.ranges = o.proximity_ranges;
  if (s.ranges.empty())
    for (double f : kRangeFactors) s.ranges.push_back(f * s.reference_range);
  // The reference range is always a setting (Fig. 5 and ratios.csv are against it).
  if (std::none_of(s.ranges.begin(), s.ranges.end(),
                   [&](double r) { return std::abs(r - s.reference_range) < 1e-12; }))
    s.ranges.push_back(s.reference_range);
  std::sort(s.ranges.begin(), s.ranges.end());
  std::vector<double> speeds = o.ssm_speeds, thetas = o.thresholds;
  std::sort(speeds.begin(), speeds.end());
  std::sort(thetas.begin(), thetas.end());
  s.settings = sim::policy_settings(s.ranges, speeds, true, thetas);
  return s;
}

std::size_t find_setting(const sim::StudyResult& r, sim::PolicyKind kind, double knob) {
  for (std::size_t p = 0; p < r.settings.size(); ++p)
    if (r.settings[p].kind == kind && std::abs(r.settings[p].knob - knob) < 1e-12) return p;
  return r.settings.size();
}

std::string knob_text(const sim::PolicySetting& s) {
  return s.kind == sim::PolicyKind::none || s.kind == sim::PolicyKind::iso_ssm_measured
             ? std::string()
             : fmt::format("{:g}", s.knob);
}
Json knob_json(const sim::PolicySetting& s) {
  return knob_text(s).empty() ? Json(nullptr) : Json(s.knob);
}

/// outcomes.csv and the per-run rows of outcomes.json.
Json write_outcomes(const fs::path& dir, const sim::StudyResult& r) {
  Json rows = Json::array();
  std::ofstream csv(dir / "outcomes.csv");
  csv << "fast_share,day,policy,setting,knob,threshold,steps,total_s,halted_s,running_s,"
         "halted_fraction,halts,cycles,tracked_steps,contacts,impacts,impacts_robot_moving,"
         "contact_s,impact_s,max_relative_speed,predictions,latency_p50_us,latency_p99_us,"
         "latency_max_us,fail_safe_halts,run_s\n";
  for (std::size_t s = 0; s < r.fast_shares.size(); ++s)
    for (std::size_t p = 0; p < r.settings.size(); ++p)
      for (std::size_t d = 0; d < r.days; ++d) {
        const auto& run = r.run(s, p, d);
        const auto& x = run.outcome;
        const auto& set = r.settings[p];
        const bool pred = set.kind == sim::PolicyKind::predictor;
        const auto& lat = run.latencies_us;
        const double p50 = quantile(lat, 0.5), p99 = quantile(lat, 0.99), pmax = quantile(lat, 1);
        csv << fmt::format(
            "{},{},{},{},{},{},{},{:.2f},{:.2f},{:.2f},{:.6f},{},{},{},{},{},{},{:.3f},{:.3f},"
            "{:.4f},{},{:.2f},{:.2f},{:.2f},{},{:.3f}\n",
            r.fast_shares[s], d, set.family(), set.label(), knob_text(set),
            pred ? knob_text(set) : "", x.steps, x.total_time, x.halted_time, x.running_time,
            x.halted_time / x.total_time, x.halts, x.cycles, x.tracked_steps, x.contacts, x.impacts,
            x.impacts_robot_moving, x.contact_time, x.impact_time, x.max_impact_speed, lat.size(),
            p50, p99, pmax, run.fail_safe_halts, run.seconds);
        Json j{{"fast_share", r.fast_shares[s]},
               {"day", d},
               {"policy", set.family()},
               {"setting", set.label()},
               {"knob", knob_json(set)},
               {"threshold", pred ? Json(set.knob) : Json(nullptr)},
               {"steps", x.steps},
               {"total_s", x.total_time},
               {"halted_s", x.halted_time},
               {"running_s", x.running_time},
               {"halts", x.halts},
               {"cycles", x.cycles},
               {"plan_time_s", x.plan_time},
               {"tracked_steps", x.tracked_steps},
               {"contacts", x.contacts},
               {"impacts", x.impacts},
               {"impacts_robot_moving", x.impacts_robot_moving},
               {"contact_s", x.contact_time},
               {"impact_s", x.impact_time},
               {"max_relative_speed", x.max_impact_speed}};
        if (pred) {
          j["predictions"] = lat.size();
          j["latency_us"] = {{"p50", p50}, {"p99", p99}, {"max", pmax}};
          j["fail_safe_halts"] = run.fail_safe_halts;
        }
        j["run_s"] = run.seconds;
        rows.push_back(std::move(j));
      }
  return rows;
}

/// summary.csv (each setting over the days) and paired.csv (each setting − the predictor).
Json write_summary(const fs::path& dir, const sim::StudyResult& r, const sim::StudySummary& sum) {
  Json settings = Json::array(), paired = Json::array();
  std::ofstream csv(dir / "summary.csv");
  csv << "fast_share,policy,setting,knob,days,impacts_per_day,impacts_per_day_ci95_low,"
         "impacts_per_day_ci95_high,halted_fraction,halted_fraction_ci95_low,"
         "halted_fraction_ci95_high\n";
  for (const auto& x : sum.settings) {
    const auto& set = r.settings[x.setting];
    csv << fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", r.fast_shares[x.share], set.family(),
                       set.label(), knob_text(set), r.days, num(x.impacts_per_day),
                       num(x.impacts_ci.low), num(x.impacts_ci.high), num(x.halted_fraction),
                       num(x.halted_ci.low), num(x.halted_ci.high));
    settings.push_back({{"fast_share", r.fast_shares[x.share]},
                        {"policy", set.family()},
                        {"setting", set.label()},
                        {"knob", knob_json(set)},
                        {"impacts_per_day", jnum(x.impacts_per_day)},
                        {"impacts_per_day_ci95", jinterval(x.impacts_ci)},
                        {"halted_fraction", jnum(x.halted_fraction)},
                        {"halted_fraction_ci95", jinterval(x.halted_ci)}});
  }
  std::ofstream pcsv(dir / "paired.csv");
  pcsv << "fast_share,threshold,policy,setting,knob,impacts_difference,"
          "impacts_difference_ci95_low,impacts_difference_ci95_high,halted_difference,"
          "halted_difference_ci95_low,halted_difference_ci95_high\n";
  for (const auto& x : sum.paired) {
    const auto& set = r.settings[x.setting];
    const double theta = r.settings[x.predictor].knob;
    const auto& i = x.impacts;
    const auto& h = x.halted;
    pcsv << fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", r.fast_shares[x.share], theta,
                        set.family(), set.label(), knob_text(set), num(i.mean_difference),
                        num(i.difference.low), num(i.difference.high), num(h.mean_difference),
                        num(h.difference.low), num(h.difference.high));
    paired.push_back({{"fast_share", r.fast_shares[x.share]},
                      {"threshold", theta},
                      {"setting", set.label()},
                      {"impacts_difference", jnum(i.mean_difference)},
                      {"impacts_difference_ci95", jinterval(i.difference)},
                      {"halted_difference", jnum(h.mean_difference)},
                      {"halted_difference_ci95", jinterval(h.difference)}});
  }
  return Json{{"settings", settings}, {"paired", paired}};
}

const char* side(int out_of_range) {
  return out_of_range > 0 ? "above" : out_of_range < 0 ? "below" : "";
}

/// matched.json and matched.csv: the predictor at each θ against each baseline's sweep.
void write_matched(const fs::path& dir, const sim::StudyResult& r, const sim::StudySummary& sum) {
  Json rows = Json::array();
  std::ofstream csv(dir / "matched.csv");
  csv << "fast_share,baseline,threshold,impacts_per_day,halted_fraction,baseline_halted_fraction,"
         "ratio,ratio_ci95_low,ratio_ci95_high,impacts_per_day_ci95_low,"
         "impacts_per_day_ci95_high,halted_fraction_ci95_low,halted_fraction_ci95_high,"
         "out_of_range,replicates_out_of_range\n";
  for (const auto& row : sum.matched) {
    const auto& m = row.matched;
    const std::string baseline = sim::PolicySetting{row.baseline, 0}.family();
    const double theta = r.settings[row.predictor].knob;
    csv << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.fast_shares[row.share],
                       baseline, theta, num(m.impacts_per_day), num(m.halted_fraction),
                       num(m.baseline_halted_fraction), num(m.ratio), num(m.ratio_ci.low),
                       num(m.ratio_ci.high), num(m.impacts_ci.low), num(m.impacts_ci.high),
                       num(m.halted_ci.low), num(m.halted_ci.high), side(m.out_of_range),
                       num(m.replicates_out_of_range, "{:.4f}"));
    rows.push_back({{"fast_share", r.fast_shares[row.share]},
                    {"baseline", baseline},
                    {"threshold", theta},
                    {"impacts_per_day", jnum(m.impacts_per_day)},
                    {"halted_fraction", jnum(m.halted_fraction)},
                    {"baseline_halted_fraction", jnum(m.baseline_halted_fraction)},
                    {"ratio", jnum(m.ratio)},
                    {"ratio_ci95", jinterval(m.ratio_ci)},
                    {"impacts_per_day_ci95", jinterval(m.impacts_ci)},
                    {"halted_fraction_ci95", jinterval(m.halted_ci)},
                    {"out_of_range", m.out_of_range != 0},
                    {"out_of_range_side", m.out_of_range ? Json(side(m.out_of_range)) : Json()},
                    {"replicates_out_of_range", m.replicates_out_of_range}});
  }
  std::ofstream(dir / "matched.json") << rows.dump(2) << "\n";
}

/// ratios.csv (Fig. 5): the predictor's halted time against the reference sensor's, both ways.
Json write_ratios(const fs::path& dir, const sim::StudyResult& r, double reference_range,
                  const std::vector<sim::Resample>& resamples) {
  Json rows = Json::array();
  std::ofstream csv(dir / "ratios.csv");
  csv << "fast_share,threshold,proximity_range_m,proximity_halted_s,hrisk_halted_s,"
         "hrisk_over_proximity,hrisk_over_proximity_ci95_low,hrisk_over_proximity_ci95_high,"
         "proximity_over_hrisk,proximity_over_hrisk_ci95_low,proximity_over_hrisk_ci95_high\n";
  const std::size_t prox = find_setting(r, sim::PolicyKind::proximity, reference_range);
  for (std::size_t s = 0; s < r.fast_shares.size(); ++s)
    for (std::size_t p = 0; p < r.settings.size(); ++p) {
      if (r.settings[p].kind != sim::PolicyKind::predictor || prox >= r.settings.size()) continue;
      const auto hp = r.halted_fraction(s, prox), hh = r.halted_fraction(s, p);
      const auto a = sim::ratio_of_means(hh, hp, resamples, 0.95);
      const auto b = sim::ratio_of_means(hp, hh, resamples, 0.95);
      const double day_s = r.run(s, p, 0).outcome.total_time;
      const double mp = sim::mean_over(hp) * day_s, mh = sim::mean_over(hh) * day_s;
      csv << fmt::format("{},{},{:.4f},{:.2f},{:.2f},{},{},{},{},{},{}\n", r.fast_shares[s],
                         r.settings[p].knob, reference_range, mp, mh, num(a.ratio), num(a.ci.low),
                         num(a.ci.high), num(b.ratio), num(b.ci.low), num(b.ci.high));
      rows.push_back({{"fast_share", r.fast_shares[s]},
                      {"threshold", r.settings[p].knob},
                      {"proximity_range_m", reference_range},
                      {"proximity_halted_s", mp},
                      {"hrisk_halted_s", mh},
                      {"hrisk_over_proximity", jnum(a.ratio)},
                      {"hrisk_over_proximity_ci95", jinterval(a.ci)},
                      {"proximity_over_hrisk", jnum(b.ratio)},
                      {"proximity_over_hrisk_ci95", jinterval(b.ci)}});
    }
  return rows;
}

/// impacts.csv (every impact, with the robot's speed: severity) and prediction_times.csv.
void write_events(const fs::path& dir, const sim::StudyResult& r, double dt) {
  std::ofstream csv(dir / "impacts.csv");
  csv << "fast_share,day,policy,setting,knob,operator,source,step,t,relative_speed,robot_speed,"
         "halt_commanded,relative,moving\n";
  std::ofstream lat(dir / "prediction_times.csv");
  lat << "fast_share,threshold,latency_us\n";
  for (std::size_t s = 0; s < r.fast_shares.size(); ++s)
    for (std::size_t p = 0; p < r.settings.size(); ++p)
      for (std::size_t d = 0; d < r.days; ++d) {
        const auto& set = r.settings[p];
        const auto& run = r.run(s, p, d);
        for (const auto& e : run.outcome.impact_events)
          csv << fmt::format("{},{},{},{},{},{},{},{},{:.2f},{:.3f},{:.3f},{},{},{}\n",
                             r.fast_shares[s], d, set.family(), set.label(), knob_text(set),
                             e.operator_id, r.operators[d][e.operator_id].source, e.step,
                             static_cast<double>(e.step) * dt, e.relative_speed, e.robot_speed,
                             e.halt_commanded ? 1 : 0, e.relative ? 1 : 0, e.moving ? 1 : 0);
        if (d == 0)
          for (float us : run.latencies_us)
            lat << r.fast_shares[s] << ',' << set.knob << ',' << us << '\n';
      }
}

/// calibration.csv: the predictor's GO decisions binned by their upper bound, over the days.
void write_calibration(const fs::path& dir, const sim::StudyResult& r, std::size_t horizon) {
  std::ofstream csv(dir / "calibration.csv");
  csv << "fast_share,threshold,bin_low,bin_high,decisions,impacts,mean_bad,mean_upper,"
         "observed_frequency,observed_ci95_low,observed_ci95_high,realized_impacts\n";
  for (std::size_t s = 0; s < r.fast_shares.size(); ++s)
    for (std::size_t p = 0; p < r.settings.size(); ++p) {
      if (r.settings[p].kind != sim::PolicyKind::predictor) continue;
      auto bins = sim::calibration_bins();
      for (std::size_t d = 0; d < r.days; ++d) {
        const auto& run = r.run(s, p, d);
        sim::add_to_calibration(bins, run.decisions, run.outcome.impact_events, horizon);
      }
      sim::finish_calibration(bins);
      for (const auto& b : bins) {
        const double n = static_cast<double>(b.decisions);
        csv << fmt::format("{},{},{:g},{:g},{},{},{},{},{},{},{},{}\n", r.fast_shares[s],
                           r.settings[p].knob, b.low, b.high, b.decisions, b.impacts,
                           num(b.sum_bad / n), num(b.sum_upper / n), num(b.observed()),
                           num(b.observed_ci.low), num(b.observed_ci.high), b.realized_impacts);
      }
    }
}

/// trace.csv (Fig. 6): the operator of day 0 who spends the most steps within the robot's
/// reach, with each setting's halts at the first share. Returns that operator's index.
std::optional<std::size_t> write_trace(const fs::path& dir, const sim::StudyResult& r,
                                       const CellSetup& cell, const models::Plan& plan) {
  const auto& sc = cell.scenario;
  const auto& operators = r.operators.front();
  std::optional<std::size_t> featured;
  std::size_t best = 0;
  const double reach = sc.robot.rho_max + cell.robot.inflation();
  for (std::size_t i = 0; i < operators.size(); ++i) {
    std::size_t n = 0;
    for (const auto& p : operators[i].p) n += (p - sc.robot.base).norm() < reach;
    if (!featured || n > best) best = n, featured = i;
  }
  std::ofstream csv(dir / "trace.csv");
  csv << "step,t,x,y,phase,robot_theta,robot_rho";
  for (const auto& set : r.settings) csv << ",halted:" << set.label();
  csv << "\n";
  if (!featured) return featured;
  const auto& op = operators[*featured];
  for (std::size_t j = 0; j < op.p.size() && op.enter_step + j < r.steps; ++j) {
    const std::size_t k = op.enter_step + j;
    const double t = static_cast<double>(k) * sc.dt;
    const auto q = plan.pose(t);  // the unprotected robot's pose (the halted runs differ)
    csv << fmt::format("{},{:.2f},{:.4f},{:.4f},\"{}\",{:.5f},{:.4f}", k, t, op.p[j].x(),
                       op.p[j].y(), plan.phase_name(t), q.theta, q.rho);
    for (std::size_t p = 0; p < r.settings.size(); ++p)
      csv << ',' << static_cast<int>(r.run(0, p, 0).halted[k]);
    csv << "\n";
  }
  return featured;
}

/// The run's constants for outcomes.json.
Json run_constants(const SimulateCommand& o, const CellSetup& cell, const sim::StudyResult& r,
                   const Sweeps& sw, const sim::StudyCell& sc_cell, const sim::StudyOptions& so,
                   const Operators& ops) {
  const auto& sc = cell.scenario;
  Json j;
  j["command"] = o.command_line;
  j["scenario"] = o.scenario;
  j["abstraction"] = o.abstraction;
  j["seed"] = o.seed;
  j["days"] = r.days;
  j["day_seeds"] = Json::array();
  for (std::size_t d = 0; d < r.days; ++d)
    j["day_seeds"].push_back(
        {{"plan", sim::plan_seed(o.seed, d)}, {"operators", sim::operator_seed(o.seed, d)}});
  j["hours"] = o.hours;
  j["steps"] = r.steps;
  j["dt"] = sc.dt;
  j["horizon_steps"] = cell.predictor_options().steps;
  j["relative_speed_threshold"] = sc.relative_speed_threshold;
  j["robot_speed_threshold"] = so.day.robot_speed_threshold;
  j["operators"] = {{"paths", ops.paths.size()},
                    {"count_per_day", Json::array()},
                    {"arrivals_per_hour", o.arrivals_per_hour},
                    {"approach_radius_m", o.approach_radius},
                    {"entry_distance_m", so.operators.min_entry_distance},
                    {"trajectories", o.trajectories},
                    {"model", o.model}};
  for (const auto& day : r.operators) j["operators"]["count_per_day"].push_back(day.size());
  j["resume_after_steps"] = o.resume_after;
  j["braking_time_s"] = so.day.braking_time;
  j["decision_latency_s"] = so.day.decision_latency;
  j["resume_time_s"] = so.day.resume_time;
  j["substeps"] = o.substeps;
  j["proximity"] = {
      {"range_m", sw.reference_range}, {"range_rule", sw.range_rule}, {"ranges_m", sw.ranges}};
  const auto& ssm = sc_cell.ssm;
  j["iso_ssm"] = {{"human_speeds", o.ssm_speeds},
                  {"reaction_time", ssm.reaction_time},
                  {"stopping_time", ssm.stopping_time},
                  {"stopping_distance", "v_r T_s / 2"},
                  {"intrusion_distance", ssm.intrusion_distance},
                  {"human_uncertainty", ssm.human_uncertainty},
                  {"robot_uncertainty", ssm.robot_uncertainty}};
  j["thresholds"] = o.thresholds;
  j["bootstrap"] = {{"replicates", o.bootstrap}, {"seed", o.seed}, {"level", 0.95}};
  return j;
}

Json cell_json(const CellSetup& cell) {
  const auto& sc = cell.scenario;
  Json stations = Json::array();
  for (const auto& st : sc.program.stations) {
    const auto seg = cell.robot.link(st.q);
    stations.push_back({{"name", st.name}, {"tip", {seg.tip.x(), seg.tip.y()}}});
  }
  return {{"workspace",
           {sc.workspace.x_min, sc.workspace.x_max, sc.workspace.y_min, sc.workspace.y_max}},
          {"base", {sc.robot.base.x(), sc.robot.base.y()}},
          {"reach", {sc.robot.rho_min, sc.robot.rho_max}},
          {"inflation_m", cell.robot.inflation()},
          {"stations", stations}};
}

/// Mean per day of each setting at each share, on stdout.
void print_summary(const sim::StudyResult& r, const sim::StudySummary& sum) {
  std::cout << fmt::format("{:>6} {:<20} {:>16} {:>22}\n", "share", "setting", "halted %",
                           "moving impacts/day");
  for (const auto& x : sum.settings)
    std::cout << fmt::format(
        "{:>6.2f} {:<20} {:>6.2f} [{:.2f}, {:.2f}] {:>7.2f} [{:.1f}, {:.1f}]\n",
        r.fast_shares[x.share], r.settings[x.setting].label(), 100 * x.halted_fraction,
        100 * x.halted_ci.low, 100 * x.halted_ci.high, x.impacts_per_day, x.impacts_ci.low,
        x.impacts_ci.high);
  for (const auto& row : sum.matched) {
    const auto& m = row.matched;
    std::cout << fmt::format(
        "share {:g} hrisk@{:g} vs {} at {:.2f} impacts/day: halted ratio {} [{}, {}]{}\n",
        r.fast_shares[row.share], r.settings[row.predictor].knob,
        sim::PolicySetting{row.baseline, 0}.family(), m.impacts_per_day, num(m.ratio, "{:.3f}"),
        num(m.ratio_ci.low, "{:.3f}"), num(m.ratio_ci.high, "{:.3f}"),
        m.out_of_range ? fmt::format(" (outside the sweep: {})", side(m.out_of_range)) : "");
  }
}

bool check_options(const SimulateCommand& o) {
  auto fail = [](const std::string& m) {
    std::cerr << "hrisk simulate: error: " << m << "\n";
    return false;
  };
  if (o.trajectories.empty() && o.model.empty())
    return fail(
        "give the operators' paths: --trajectories FILES (e.g. ETH/UCY) and/or --model "
        "motion-model.json");
  // Each value's range is checked by its option's validator; what is left spans options.
  if (o.thresholds.empty()) return fail("--thresholds must not be empty");
  if (o.days == 0) return fail("--days must be at least 1");
  const double draws = static_cast<double>(o.bootstrap) * static_cast<double>(o.days);
  if (draws > kMaxBootstrapDraws)
    return fail(fmt::format(
        "the bootstrap would draw {:.3g} day indices (--bootstrap {} x --days {}), held in "
        "memory (about {}); at most {:g}: fewer --bootstrap replicates",
        draws, o.bootstrap, o.days, bytes_text(8 * draws), kMaxBootstrapDraws));
  return true;
}

/// The shares of fast motion, each checked against the task program.
std::optional<std::vector<double>> fast_shares(const SimulateCommand& o,
                                               const models::Scenario& sc) {
  std::vector<double> shares = o.fast_shares;
  if (shares.empty()) shares.push_back(models::expected_fast_share(sc.program));
  for (double share : shares)
    if (!models::with_fast_share(sc.program, share)) {
      std::cerr << fmt::format(
          "hrisk simulate: error: --fast-share {}: the task program of {} cannot reach this "
          "share of fast motion (its moves alone are too slow, or it has no dwell)\n",
          share, o.scenario);
      return std::nullopt;
    }
  return shares;
}

int plot(const SimulateCommand& o) {
  const std::string script = find_script("plot_simulate.py");
  if (script.empty()) {
    std::cerr << "error: scripts/plot_simulate.py not found (set HRISK_SCRIPTS_DIR)\n";
    return 1;
  }
  const int rc = run_program({python_interpreter(), script, o.out});
  if (rc != 0) {
    std::cerr << fmt::format(
        "error: the plot script failed (exit {}); it needs Python 3 with matplotlib (Debian: "
        "python3-matplotlib); --no-plot skips the figures\n",
        rc);
    return 1;
  }
  return 0;
}

sim::StudyCell make_study_cell(const CellSetup& cell) {
  sim::StudyCell c;
  c.scenario = &cell.scenario;
  c.transitions = cell.transitions.get();
  c.predictor = cell.predictor_options();
  c.ssm.stopping_time = cell.scenario.stop_time;
  return c;
}

sim::StudyOptions study_options(const SimulateCommand& o, const models::Scenario& sc,
                                const Sweeps& sweeps, const std::vector<double>& shares) {
  sim::StudyOptions so;
  so.fast_shares = shares;
  so.settings = sweeps.settings;
  so.days = o.days;
  so.hours = o.hours;
  so.seed = o.seed;
  so.threads = o.threads;
  so.operators.arrivals_per_hour = o.arrivals_per_hour;
  so.operators.approach_radius = o.approach_radius;
  // People walk into the view: first seen beyond the reference sensor's range of the arm.
  so.operators.min_entry_distance = o.entry_distance.value_or(
      sc.robot.rho_max + sc.planar_robot().inflation() + sweeps.reference_range);
  so.day = sim::day_options(sc, 0);
  if (o.braking_time) so.day.braking_time = *o.braking_time;
  so.day.substeps = o.substeps;
  so.day.resume_after = o.resume_after;
  return so;
}

int run_simulate(const SimulateCommand& o) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (!check_options(o)) return 1;
  auto cell = load_cell(o.scenario, o.abstraction, o.seed, 0);
  if (!cell) return 1;
  const models::Scenario& sc = cell->scenario;
  const auto ops = load_operators(o, sc);
  const auto shares = ops ? fast_shares(o, sc) : std::nullopt;
  if (!shares) return 1;
  Json prov;
  if (!provenance(o, *cell, *ops, prov)) return 1;
  const Sweeps sweeps = make_sweeps(o, sc, *ops);
  std::cout << fmt::format("proximity sensor range {:.3f} m ({}); swept over {:.3g} m\n",
                           sweeps.reference_range, sweeps.range_rule,
                           fmt::join(sweeps.ranges, ", "));

  const sim::StudyCell study_cell = make_study_cell(*cell);
  sim::StudyOptions so = study_options(o, sc, sweeps, *shares);
  Progress progress(isatty(STDERR_FILENO) != 0);
  so.progress = [&](std::size_t n, std::size_t total) { progress.add(n, total); };
  sim::StudyResult result;
  try {
    result = sim::run_study(study_cell, ops->paths, so);
  } catch (const std::exception& e) {
    progress.finish();
    std::cerr << "hrisk simulate: error: " << e.what() << "\n";
    return 1;
  }
  progress.finish();

  sim::BootstrapOptions bo;
  bo.replicates = o.bootstrap;
  bo.seed = o.seed;
  const auto summary = sim::summarize_study(result, bo);
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    std::cerr << fmt::format("{}: error: cannot create the directory: {}\n", o.out, ec.message());
    return 1;
  }
  const fs::path dir(o.out);
  Json j = run_constants(o, *cell, result, sweeps, study_cell, so, *ops);
  j["provenance"] = prov;
  j["cell"] = cell_json(*cell);
  j["fast_shares"] = *shares;
  j["settings"] = Json::array();
  for (const auto& s : result.settings)
    j["settings"].push_back(
        {{"policy", s.family()}, {"setting", s.label()}, {"knob", knob_json(s)}});
  const models::Plan plan0 = models::realize(*models::with_fast_share(sc.program, shares->front()),
                                             sim::plan_seed(o.seed, 0), o.hours * 3600 + 120);
  const auto featured = write_trace(dir, result, *cell, plan0);
  j["featured_operator"] = featured
                               ? Json{{"id", *featured},
                                      {"source", result.operators[0][*featured].source},
                                      {"enter_step", result.operators[0][*featured].enter_step}}
                               : Json(nullptr);
  j["outcomes"] = write_outcomes(dir, result);
  j["summary"] = write_summary(dir, result, summary);
  j["ratios"] =
      write_ratios(dir, result, sweeps.reference_range, sim::bootstrap_resamples(result.days, bo));
  write_matched(dir, result, summary);
  write_events(dir, result, sc.dt);
  write_calibration(dir, result, study_cell.predictor.steps);
  std::size_t predictions = 0;
  for (const auto& run : result.runs) predictions += run.latencies_us.size();
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  j["runtime"] = {{"seconds", elapsed}, {"threads", o.threads}, {"predictions", predictions}};
  std::ofstream(dir / "outcomes.json") << j.dump(2) << "\n";

  std::cout << fmt::format(
      "{} days × {} shares × {} settings, {} h each ({} steps of {} s); "
      "{} paths; {} predictions; {:.1f} s\n",
      result.days, shares->size(), result.settings.size(), o.hours, result.steps, sc.dt,
      ops->paths.size(), predictions, elapsed);
  print_summary(result, summary);
  std::cout << "wrote " << (dir / "outcomes.csv").string()
            << ", outcomes.json, summary.csv, paired.csv, matched.csv, matched.json, ratios.csv, "
               "calibration.csv, prediction_times.csv, impacts.csv, trace.csv\n";
  return o.no_plot ? 0 : plot(o);
}

}  // namespace

void register_simulate(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<SimulateCommand>();
  auto* cmd = app.add_subcommand(
      "simulate",
      "Simulate paired working days of a robot cell: the hrisk predictor against a proximity "
      "sensor and ISO/TS 15066 speed and separation monitoring, each policy's knob swept, "
      "compared at matched safety (docs/simulate-output.md)");
  cmd->add_option("--scenario", o->scenario, "scenario file (.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--abstraction", o->abstraction, "abstraction file (.hra, hrisk abstract)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--hours", o->hours, "length of each day, h (default 8)")
      ->check(positive_up_to(kMaxHours));
  cmd->add_option("--days", o->days,
                  "paired days: every setting runs on the same operators and plan (default 1)")
      ->check(integer_in(0, kMaxDays));  // 0: refused by check_options, with its own message
  cmd->add_option("--thresholds", o->thresholds,
                  "halt thresholds θ of the predictor (default 0.001,0.01,0.05,0.1)")
      ->delimiter(',')
      ->check(positive_up_to(1));
  cmd->add_option("--fast-share", o->fast_shares,
                  "shares of fast motion to simulate, dwells rescaled (default: the scenario's)")
      ->delimiter(',')
      ->check(real_in(0, 1));
  cmd->add_option("--proximity-ranges", o->proximity_ranges,
                  "m: the proximity sensor's ranges swept (default 0.25,0.5,0.75,1,1.25,1.5 × the "
                  "reference range, which is always included)")
      ->delimiter(',')
      ->check(positive_up_to(kMaxDistance));
  cmd->add_option("--proximity-quantile", o->proximity_quantile,
                  "the reference range is this quantile of the distance a person covers in "
                  "T_stop on the operators' paths (default 0.999)")
      ->check(positive_up_to(1));
  cmd->add_option("--max-human-speed", o->max_human_speed,
                  "m/s: instead, the reference range is this speed times T_stop")
      ->check(positive_up_to(kMaxSpeed));
  cmd->add_option("--ssm-speeds", o->ssm_speeds,
                  "m/s: ISO/TS 15066 SSM's assumed human speeds swept (default "
                  "0.4,0.8,1.2,1.6,2.0)")
      ->delimiter(',')
      ->check(real_in(0, kMaxSpeed));
  cmd->add_option("--seed", o->seed,
                  "seed of the plans, the operators, their paths and the bootstrap (default 1)")
      ->check(seed());
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option("--trajectories", o->trajectories,
                  "recorded trajectory files (ETH/UCY or CSV), placed around the robot")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model", o->model, "motion-model.json: paths simulated from the model")
      ->check(CLI::ExistingFile);
  cmd->add_option("--predictor-model", o->predictor_model,
                  "the motion-model.json the abstraction was built from: its training files are "
                  "compared with the operators' (held_out in outcomes.json)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--arrivals-per-hour", o->arrivals_per_hour,
                  "rate of the Poisson process of operators entering (default 30)")
      ->check(positive_up_to(3600));
  cmd->add_option("--approach-radius", o->approach_radius,
                  "m: paths are centred uniformly within this distance of the base (default 1.8)")
      ->check(real_in(0, kMaxDistance));
  cmd->add_option("--entry-distance", o->entry_distance,
                  "m: operators are first seen at least this far from the base (default: reach + "
                  "inflation + the reference proximity range, so every policy sees them coming; "
                  "0: anywhere, as a recorded track may start mid-scene)")
      ->check(real_in(0, kMaxDistance));
  cmd->add_option("--min-path-length", o->min_path_length,
                  "m: shorter paths are not used (default 2)")
      ->check(real_in(0, kMaxDistance));
  cmd->add_option("--braking-time", o->braking_time,
                  "s: after a halt takes effect the robot slows to a stop over this time "
                  "(default T_stop; 0: it stops at once)")
      ->check(real_in(0, 60));
  cmd->add_option("--resume-after", o->resume_after,
                  "a halted robot resumes after this many consecutive go decisions (default 1)")
      ->check(integer_in(1, 1'000'000));
  cmd->add_option("--substeps", o->substeps,
                  "checks of the true trajectories for contacts per step (default 10)")
      ->check(integer_in(1, 1000));
  cmd->add_option("--threads", o->threads,
                  "days simulated in parallel (default 0: the hardware's threads)")
      ->check(integer_in(0, kMaxThreads));
  cmd->add_option("--bootstrap", o->bootstrap,
                  "bootstrap replicates over the days for the 95 % intervals (default 2000)")
      ->check(integer_in(1, 1'000'000));
  cmd->add_flag("--no-plot", o->no_plot, "do not draw the figures");
  cmd->callback([o, &exit_code] {
    std::string cl =
        fmt::format("hrisk simulate --scenario {} --abstraction {} --hours {} --days {} --seed {}",
                    o->scenario, o->abstraction, o->hours, o->days, o->seed);
    cl += " --thresholds " + fmt::format("{}", fmt::join(o->thresholds, ","));
    if (!o->fast_shares.empty())
      cl += " --fast-share " + fmt::format("{}", fmt::join(o->fast_shares, ","));
    if (!o->proximity_ranges.empty())
      cl += " --proximity-ranges " + fmt::format("{}", fmt::join(o->proximity_ranges, ","));
    cl += " --ssm-speeds " + fmt::format("{}", fmt::join(o->ssm_speeds, ","));
    if (!o->trajectories.empty())
      cl += " --trajectories " + fmt::format("{}", fmt::join(o->trajectories, " "));
    if (!o->model.empty()) cl += " --model " + o->model;
    if (!o->predictor_model.empty()) cl += " --predictor-model " + o->predictor_model;
    cl += " --out " + o->out;
    o->command_line = cl;
    exit_code = run_simulate(*o);
  });
}

}  // namespace hrisk::cli
