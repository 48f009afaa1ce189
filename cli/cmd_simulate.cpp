// hrisk simulate: working days of a robot cell — the hrisk predictor against a proximity sensor
// and ISO/TS 15066 speed and separation monitoring, every policy's knob swept, on paired days,
// compared at matched safety (issues 7 and 12). The study is sim::run_study; this file parses
// the options, gathers the operators' paths and writes the outputs (docs/simulate-output.md).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "abstraction/abstraction_file.hpp"
#include "abstraction/detail/sha256.hpp"
#include "abstraction/load_trajectories.hpp"
#include "abstraction/motion_model_file.hpp"
#include "abstraction/motion_model_fit.hpp"
#include "base/output_file.hpp"
#include "cli/cell_setup.hpp"
#include "cli/cli_options.hpp"
#include "cli/commands.hpp"
#include "cli/progress_bar.hpp"
#include "cli/scripts.hpp"
#include "sim/baselines.hpp"
#include "sim/matched.hpp"
#include "sim/operators.hpp"
#include "sim/study.hpp"
#include "sim/study_outputs.hpp"
#include "sim/working_day.hpp"
#include "workcell/calibration.hpp"

namespace hrisk::cli {

namespace {

namespace fs = std::filesystem;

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
  std::string record;                   // --record DIR
  double tracker_noise = 0;             // m
  std::optional<double> tracker_sigma;  // m, what the predictor assumes (default: tracker_noise)
  double dropout = 0;
  std::vector<std::string> trajectories;
  std::string model, predictor_model;
  std::string calibration;        // --calibration FILE: the predictor decides on its bounds
  std::string write_calibration;  // --write-calibration FILE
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
  sim::Provenance provenance;  // the operators' part; provenance() adds the predictor's
};

std::optional<Operators> load_operators(const SimulateCommand& o, const workcell::Scenario& sc) {
  Operators ops;
  if (!o.trajectories.empty()) {
    auto loaded = abstraction::load_trajectories(o.trajectories, {});
    if (!loaded.errors.empty()) {
      for (const auto& e : loaded.errors) std::cerr << abstraction::format_error(e) << "\n";
      return std::nullopt;
    }
    for (const auto& f : loaded.set.files)
      ops.provenance.operator_tracks.push_back({f.path, f.sha256});
    ops.paths = sim::recorded_paths(loaded.set.tracks, loaded.set.dt, sc.dt, o.min_path_length);
  }
  if (!o.model.empty()) {
    auto m = abstraction::load_motion_model(o.model);
    if (!m.model) {
      std::cerr << m.error << "\n";
      return std::nullopt;
    }
    const auto params = abstraction::to_parameters(m.model->fit, abstraction::PdfChoice::selected);
    ops.provenance.operator_model =
        sim::FileRecord{o.model, abstraction::detail::sha256_hex(read_file(o.model).value_or(""))};
    ops.provenance.operator_model_checksum = abstraction::motion_model_checksum(params);
    for (const auto& f : m.model->inputs) ops.provenance.operator_model_inputs.insert(f.sha256);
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

/// The predictor's motion model (--predictor-model) in the provenance record, checked against
/// the abstraction; sim::held_out compares its training files with the operators'. Returns
/// false on a model that does not load or does not match the abstraction (error printed).
bool provenance(const SimulateCommand& o, const CellSetup& cell, sim::Provenance& out) {
  out.abstraction_checksum = cell.abstraction.motion_model_checksum();
  if (o.predictor_model.empty()) return true;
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
  out.predictor_model = o.predictor_model;
  for (const auto& f : m.model->inputs) out.training_files.push_back({f.path, f.sha256});
  return true;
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
        sim::PolicySetting{row.baseline, 0}.family(), m.impacts_per_day,
        sim::csv_number(m.ratio, "{:.3f}"), sim::csv_number(m.ratio_ci.low, "{:.3f}"),
        sim::csv_number(m.ratio_ci.high, "{:.3f}"),
        m.out_of_range
            ? fmt::format(" (outside the sweep: {})", sim::out_of_range_side(m.out_of_range))
            : "");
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
                                               const workcell::Scenario& sc) {
  std::vector<double> shares = o.fast_shares;
  if (shares.empty()) shares.push_back(workcell::expected_fast_share(sc.program));
  for (double share : shares)
    if (!workcell::with_fast_share(sc.program, share)) {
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

sim::StudyOptions study_options(const SimulateCommand& o, const workcell::Scenario& sc,
                                const sim::Sweeps& sweeps, const std::vector<double>& shares) {
  sim::StudyOptions so;
  so.fast_shares = shares;
  so.settings = sweeps.settings;
  so.days = o.days;
  so.hours = o.hours;
  so.seed = o.seed;
  so.threads = o.threads;
  so.record_dir = o.record;
  so.operators.arrivals_per_hour = o.arrivals_per_hour;
  so.operators.approach_radius = o.approach_radius;
  // People walk into the view: first seen beyond the reference sensor's range of the arm.
  so.operators.min_entry_distance = o.entry_distance.value_or(
      sc.robot.rho_max + sc.planar_robot().inflation() + sweeps.reference_range);
  so.day = sim::day_options(sc, 0);
  if (o.braking_time) so.day.braking_time = *o.braking_time;
  so.day.substeps = o.substeps;
  so.day.resume_after = o.resume_after;
  so.day.tracker_noise = o.tracker_noise;
  so.day.dropout = o.dropout;
  return so;
}

/// The sweeps as given on the command line.
sim::SweepOptions sweep_options(const SimulateCommand& o) {
  sim::SweepOptions s;
  s.max_human_speed = o.max_human_speed;
  s.proximity_quantile = o.proximity_quantile;
  s.proximity_ranges = o.proximity_ranges;
  s.ssm_speeds = o.ssm_speeds;
  s.thresholds = o.thresholds;
  return s;
}

/// The study's record for outcomes.json.
sim::StudyRecord study_record(const SimulateCommand& o, const Operators& ops,
                              const sim::SweepOptions& sweep, const sim::Sweeps& sweeps,
                              const sim::StudyOptions& so, const sim::BootstrapOptions& bo) {
  sim::StudyRecord r;
  r.command = o.command_line;
  r.scenario = o.scenario;
  r.abstraction = o.abstraction;
  r.trajectories = o.trajectories;
  r.model = o.model;
  r.operator_paths = ops.paths.size();
  r.provenance = ops.provenance;
  r.sweep = sweep;
  r.sweeps = sweeps;
  r.options = so;
  r.bootstrap = bo;
  return r;
}

/// The decisions (or impacts) of a calibration table.
std::size_t calibration_total(const workcell::Calibration& table, bool impacts) {
  std::size_t n = 0;
  for (const auto& b : table.bins) n += impacts ? b.impacts : b.decisions;
  return n;
}

/// Refuses an output file of --out that is one of the inputs; false on an error (printed).
bool check_outputs(const SimulateCommand& o) {
  std::vector<fs::path> inputs{o.scenario, o.abstraction, o.model, o.predictor_model,
                               o.calibration};
  inputs.insert(inputs.end(), o.trajectories.begin(), o.trajectories.end());
  if (!o.write_calibration.empty())
    if (auto e = base::output_is_input(o.write_calibration, inputs)) {
      std::cerr << *e << "\n";
      return false;
    }
  for (const char* name :
       {"outcomes.csv", "outcomes.json", "summary.csv", "paired.csv", "matched.csv", "matched.json",
        "ratios.csv", "calibration.csv", "prediction_times.csv", "impacts.csv", "trace.csv"})
    if (auto e = base::output_is_input(fs::path(o.out) / name, inputs)) {
      std::cerr << *e << "\n";
      return false;
    }
  return true;
}

int run_simulate(const SimulateCommand& o) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (!check_options(o) || !check_outputs(o)) return 1;
  auto cell = load_cell(o.scenario, o.abstraction, o.seed, 0);
  if (!cell) return 1;
  const workcell::Scenario& sc = cell->scenario;
  auto ops = load_operators(o, sc);
  const auto shares = ops ? fast_shares(o, sc) : std::nullopt;
  if (!shares) return 1;
  if (!provenance(o, *cell, ops->provenance)) return 1;
  const sim::SweepOptions sweep = sweep_options(o);
  const sim::Sweeps sweeps = sim::make_sweeps(sweep, sc, ops->paths);
  std::cout << fmt::format("proximity sensor range {:.3f} m ({}); swept over {:.3g} m\n",
                           sweeps.reference_range, sweeps.range_rule,
                           fmt::join(sweeps.ranges, ", "));

  sim::StudyCell study_cell = make_study_cell(*cell);
  // A calibration table bins the model's own bound for each state: every prediction runs to
  // the horizon, unpruned (the verdicts are the same; an early exit's bound would sit just
  // below each setting's θ, and the deployed rule's just below another threshold).
  study_cell.exact_bounds = !o.write_calibration.empty();
  study_cell.tracker_sigma = o.tracker_sigma.value_or(o.tracker_noise);
  if (!o.calibration.empty()) {
    auto loaded = workcell::load_calibration_for(o.calibration, cell->abstraction, o.abstraction);
    if (!loaded.calibration) {
      std::cerr << loaded.error << "\n";
      return 1;
    }
    if (auto e = workcell::tracker_mismatch(*loaded.calibration, o.calibration,
                                            study_cell.tracker_sigma)) {
      std::cerr << *e << "\n";
      return 1;
    }
    study_cell.calibration =
        std::make_shared<const workcell::Calibration>(std::move(*loaded.calibration));
  }
  sim::StudyOptions so = study_options(o, sc, sweeps, *shares);
  ProgressBar progress;
  so.progress = [&](std::size_t n, std::size_t total) { progress.add("simulating", n, total); };
  sim::StudyResult result;
  try {
    result = sim::run_study(study_cell, ops->paths, so);
  } catch (const std::exception& e) {
    progress.finish();
    std::cerr << "hrisk simulate: error: " << e.what() << "\n";
    return 1;
  }
  progress.finish();
  if (!o.record.empty())
    for (const auto& setting : so.settings) {
      if (setting.kind != sim::PolicyKind::predictor) continue;
      const fs::path replay = fs::path(o.record) / setting.label() / "replay.txt";
      if (auto e = base::write_file(
              replay,
              fmt::format("hrisk monitor --scenario {} --abstraction {}{}{} --threshold {} "
                          "--seed {} --fast-share {} --plan-duration {} --tick-timeout -1 "
                          "--deadline-ms 1000000 < {}\n",
                          o.scenario, o.abstraction,
                          o.calibration.empty() ? "" : " --calibration " + o.calibration,
                          study_cell.tracker_sigma > 0
                              ? fmt::format(" --tracker-sigma {}", study_cell.tracker_sigma)
                              : "",
                          setting.knob, sim::plan_seed(o.seed, 0), so.fast_shares[0],
                          so.hours * 3600 + 120,
                          (fs::path(o.record) / setting.label() / "stream.jsonl").string()))) {
        std::cerr << *e << "\n";
        return 1;
      }
    }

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
  const sim::StudyFiles files =
      sim::write_study_outputs(dir, study_record(o, *ops, sweep, sweeps, so, bo), study_cell,
                               cell->robot, result, summary, wall_start);
  if (files.error) {
    std::cerr << *files.error << "\n";
    return 1;
  }
  if (!o.write_calibration.empty()) {
    workcell::Calibration table;
    table.abstraction_checksum = workcell::abstraction_checksum(cell->abstraction);
    table.tracker_sigma = study_cell.tracker_sigma;
    table.scenario = o.scenario;
    table.source = o.command_line;
    table.bins = sim::calibration_counts(result);
    workcell::set_bounds(table.bins, table.confidence);
    if (auto e = base::write_file(o.write_calibration, workcell::calibration_json(table))) {
      std::cerr << *e << "\n";
      return 1;
    }
    std::cout << fmt::format("wrote the calibration table {} ({} GO decisions, {} impacts)\n",
                             o.write_calibration, calibration_total(table, false),
                             calibration_total(table, true));
  }
  std::cout << fmt::format(
      "{} days × {} shares × {} settings, {} h each ({} steps of {} s); "
      "{} paths; {} predictions; {:.1f} s\n",
      result.days, shares->size(), result.settings.size(), o.hours, result.steps, sc.dt,
      ops->paths.size(), files.predictions, files.seconds);
  print_summary(result, summary);
  std::cout << "wrote " << (dir / "outcomes.csv").string()
            << ", outcomes.json, summary.csv, paired.csv, matched.csv, matched.json, ratios.csv, "
               "calibration.csv, prediction_times.csv, impacts.csv, trace.csv\n";
  return o.no_plot ? 0 : plot(o);
}

/// The command line recorded in outcomes.json.
std::string command_line(const SimulateCommand& o) {
  std::string cl =
      fmt::format("hrisk simulate --scenario {} --abstraction {} --hours {} --days {} --seed {}",
                  o.scenario, o.abstraction, o.hours, o.days, o.seed);
  cl += " --thresholds " + fmt::format("{}", fmt::join(o.thresholds, ","));
  if (!o.fast_shares.empty())
    cl += " --fast-share " + fmt::format("{}", fmt::join(o.fast_shares, ","));
  if (!o.proximity_ranges.empty())
    cl += " --proximity-ranges " + fmt::format("{}", fmt::join(o.proximity_ranges, ","));
  cl += " --ssm-speeds " + fmt::format("{}", fmt::join(o.ssm_speeds, ","));
  if (!o.trajectories.empty())
    cl += " --trajectories " + fmt::format("{}", fmt::join(o.trajectories, " "));
  if (!o.model.empty()) cl += " --model " + o.model;
  if (!o.predictor_model.empty()) cl += " --predictor-model " + o.predictor_model;
  if (o.tracker_noise > 0) cl += fmt::format(" --tracker-noise {}", o.tracker_noise);
  if (o.dropout > 0) cl += fmt::format(" --dropout {}", o.dropout);
  if (o.tracker_sigma) cl += fmt::format(" --tracker-sigma {}", *o.tracker_sigma);
  if (!o.calibration.empty()) cl += " --calibration " + o.calibration;
  if (!o.write_calibration.empty()) cl += " --write-calibration " + o.write_calibration;
  cl += " --out " + o.out;
  return cl;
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
  cmd->add_option("--tracker-noise", o->tracker_noise,
                  "m: Gaussian position noise per tracker sample and axis, the same for every "
                  "policy (default 0: exact)")
      ->check(real_in(0, 1));
  cmd->add_option("--tracker-sigma", o->tracker_sigma,
                  "m: the tracker noise the predictor assumes: it starts each prediction from "
                  "the cells the estimate's error allows (default: --tracker-noise; 0: the point)")
      ->check(real_in(0, 1));
  cmd->add_option(
         "--dropout", o->dropout,
         "probability that a tracker sample is missed, the same for every policy (default 0)")
      ->check(real_in(0, 0.9));
  cmd->add_option("--record", o->record,
                  "for each predictor setting, record the first day's monitor input and decisions "
                  "in DIR/<setting>/stream.jsonl and decisions.jsonl, and the hrisk monitor "
                  "command that replays them in DIR/<setting>/replay.txt");
  cmd->add_option("--trajectories", o->trajectories,
                  "recorded trajectory files (ETH/UCY or CSV), placed around the robot")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model", o->model, "motion-model.json: paths simulated from the model")
      ->check(CLI::ExistingFile);
  cmd->add_option("--predictor-model", o->predictor_model,
                  "the motion-model.json the abstraction was built from: its training files are "
                  "compared with the operators' (held_out in outcomes.json)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--calibration", o->calibration,
                  "a calibration table of the abstraction (hrisk-calibration JSON, "
                  "--write-calibration): the predictor decides on the calibrated bounds")
      ->check(CLI::ExistingFile);
  cmd->add_option("--write-calibration", o->write_calibration,
                  "write the calibration table of this run's predictor GO decisions (every "
                  "share and threshold pooled) to FILE: run it on operators held apart from the "
                  "motion model's fit (docs/prediction.md)");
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
    o->command_line = command_line(*o);
    exit_code = run_simulate(*o);
  });
}

}  // namespace hrisk::cli
