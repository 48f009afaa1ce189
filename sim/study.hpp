#pragma once
// sim/: the working day. Operators walking recorded or simulated paths, the policies (the hrisk
// predictor, a proximity sensor, ISO/TS 15066 speed and separation monitoring), braking and
// impacts, and the study over paired seeds and settings with its matched-safety reports.
// Depends on models/, checker/ and abstraction/.
//
// The experiment of `hrisk simulate` (issue 12, item 4): every policy setting on the same N
// paired days for each share of fast motion, and the statistics over the days.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "models/cell_transitions.hpp"
#include "sim/baselines.hpp"
#include "sim/matched.hpp"
#include "sim/operators.hpp"
#include "sim/policies.hpp"
#include "sim/working_day.hpp"
#include "workcell/calibration.hpp"
#include "workcell/collision_predictor.hpp"
#include "workcell/scenario.hpp"

namespace hrisk::sim {

/// A policy family and its knob.
enum class PolicyKind { none, proximity, iso_ssm, iso_ssm_measured, predictor };

/// One policy setting of the study: the family and the value of its knob — the threshold θ
/// (predictor), the range in m (proximity), the assumed human speed in m/s (iso_ssm); unused
/// (0) for none and iso_ssm_measured.
struct PolicySetting {
  PolicyKind kind = PolicyKind::none;
  double knob = 0;
  /// "none", "proximity", "iso_ssm", "iso_ssm_measured", "hrisk".
  std::string family() const;
  /// The family with its knob: "hrisk@0.01", "proximity@1.6m", "iso_ssm@1.6mps", "none".
  std::string label() const;
};

/// The settings in the study's order: none, the proximity ranges, the SSM speeds, SSM with the
/// measured speed (if `ssm_measured`), the thresholds.
std::vector<PolicySetting> policy_settings(std::span<const double> proximity_ranges,
                                           std::span<const double> ssm_speeds, bool ssm_measured,
                                           std::span<const double> thresholds);

/// The paper's proximity range: the `quantile` of the distance (straight-line displacement) a
/// person covers in `duration` s, over every window of every path — windows starting at each
/// sample, the end position interpolated linearly between the samples (`dt` apart) — pooled
/// over the paths. 0 when no path is long enough.
double covered_distance_quantile(std::span<const SourcePath> paths, double dt, double duration,
                                 double quantile);

/// A predictor decision about one tracked human (its step, person and probability bounds).
using Decision = PredictorPolicy::Decision;

/// What the policies are built from; the pointers must outlive the study.
struct StudyCell {
  const workcell::Scenario* scenario = nullptr;
  const models::CellTransitions* transitions = nullptr;
  workcell::PredictorOptions predictor;  ///< the scenario's; θ is set per setting
  SsmParameters ssm;                     ///< human_speed is set per setting
  /// The predictor's calibration (null: its own bounds decide).
  std::shared_ptr<const workcell::Calibration> calibration;
  /// Every prediction to the horizon, unpruned (DecisionOptions::exact_bounds): the runs that
  /// make a calibration table.
  bool exact_bounds = false;
  /// m, the tracker noise the predictor's rule assumes (DecisionOptions::tracker_sigma).
  double tracker_sigma = 0;
};

/// The experiment matrix.
struct StudyOptions {
  std::vector<double> fast_shares;      ///< one plan per share and day
  std::vector<PolicySetting> settings;  ///< policy_settings(...)
  std::size_t days = 1;
  double hours = 8;
  std::uint64_t seed = 1;
  unsigned threads = 0;  ///< 0: hardware_concurrency
  OperatorOptions operators;
  DayOptions day;  ///< steps are set from hours; progress is ignored
  /// Non-empty: for each predictor setting, the first share's first day writes
  /// `record_dir/<setting>/stream.jsonl` (the monitor's input: per tick a robot line, the
  /// samples, an end line) and `decisions.jsonl` (the monitor's decisions).
  std::filesystem::path record_dir;
  /// Called from the worker threads with (steps simulated, steps in the study).
  std::function<void(std::size_t, std::size_t)> progress;
};

/// The seeds of day d: the plan's dwell draws use plan_seed, the operators' schedule
/// operator_seed. Day 0 is (seed, seed + 1), the single day of earlier versions.
std::uint64_t plan_seed(std::uint64_t seed, std::size_t day);
std::uint64_t operator_seed(std::uint64_t seed, std::size_t day);

/// One simulated day of one setting.
struct StudyRun {
  DayOutcome outcome;
  std::vector<float> latencies_us;  ///< predictor only
  std::size_t fail_safe_halts = 0;  ///< predictor only
  /// Predictor only: its GO decisions at the steps where the robot was commanded to run on
  /// (no person's prediction halted it), fail-safe halts excluded.
  std::vector<Decision> decisions;
  std::vector<std::uint8_t> halted;  ///< per step; first share, day 0 only (the trace)
  double seconds = 0;
};

/// Everything simulated. run(s, p, d) is share s, setting p, day d.
struct StudyResult {
  std::vector<double> fast_shares;
  std::vector<PolicySetting> settings;
  std::size_t days = 0;
  std::size_t steps = 0;                         ///< per day
  std::vector<std::vector<Operator>> operators;  ///< per day (the same for every setting)
  std::vector<StudyRun> runs;

  const StudyRun& run(std::size_t share, std::size_t setting, std::size_t day) const {
    return runs[(share * settings.size() + setting) * days + day];
  }
  /// Moving-robot impacts (DayOutcome::impacts_robot_moving), one value per day.
  std::vector<double> impacts_per_day(std::size_t share, std::size_t setting) const;
  /// Halted time over the day's length, one value per day.
  std::vector<double> halted_fraction(std::size_t share, std::size_t setting) const;
};

/// Simulates every share × setting × day in parallel. Day d uses the same operators and the
/// same plan dwells for every setting (paired days). Throws std::invalid_argument for a share
/// the task program cannot reach (check with workcell::with_fast_share first) and rethrows any
/// exception of a worker.
StudyResult run_study(const StudyCell& cell, std::span<const SourcePath> paths,
                      const StudyOptions& options);

/// A setting's moving-robot impacts per day and halted fraction over the days.
struct SettingSummary {
  std::size_t share = 0, setting = 0;
  double impacts_per_day = 0, halted_fraction = 0;
  Interval impacts_ci, halted_ci;
};

/// A setting against the predictor at one θ on the same days: differences setting − predictor.
struct PairedComparison {
  std::size_t share = 0, setting = 0, predictor = 0;  ///< indices into the settings
  PairedSummary impacts, halted;
};

/// The predictor at one θ against one baseline family at matched safety.
struct MatchedRow {
  std::size_t share = 0, predictor = 0;
  PolicyKind baseline = PolicyKind::proximity;
  MatchedRatio matched;
};

/// The statistics of a study; the same bootstrap resamples of the days serve every row.
struct StudySummary {
  std::vector<SettingSummary> settings;
  std::vector<PairedComparison> paired;
  std::vector<MatchedRow> matched;  ///< share × {proximity, iso_ssm} × θ
};

StudySummary summarize_study(const StudyResult& result, const BootstrapOptions& bootstrap);

/// GO decisions binned by their upper bound. `impacts`: how many of them the prediction got
/// wrong in the sense it claims — the person, on their true path, would be hit by the robot
/// doing what the GO committed it to (Decision::committed_impact; the calibration). Also
/// `realized_impacts`: a moving-robot impact of that person did start within the horizon in
/// the day as it ran (which later GO decisions, not this one, may have allowed).
struct CalibrationBin {
  double low = 0, high = 0;  ///< [low, high) of the upper bound (the last bin includes 1)
  std::size_t decisions = 0, impacts = 0, realized_impacts = 0;
  double sum_bad = 0, sum_upper = 0;  ///< of Decision::bad and ::upper
  double observed() const;            ///< impacts / decisions (NaN without decisions)
  Interval observed_ci;               ///< Wilson 95 %, set by finish_calibration
};

/// Empty log-spaced bins: [0, 1e-6), then `per_decade` bins per decade from 1e-6 up to 1.
std::vector<CalibrationBin> calibration_bins(int per_decade = 1);

/// Adds one day's decisions: `impacts` counts Decision::committed_impact; a realized impact
/// follows a decision at step k if a moving-robot ImpactEvent (`moving`) of the same operator
/// starts at a step in [k, k + horizon).
void add_to_calibration(std::vector<CalibrationBin>& bins, std::span<const Decision> decisions,
                        std::span<const ImpactEvent> impacts, std::size_t horizon);

/// Sets every bin's Wilson interval.
void finish_calibration(std::vector<CalibrationBin>& bins);

/// The counts of a calibration table (workcell/calibration.hpp, `hrisk simulate
/// --write-calibration`): the predictor's GO decisions of every share and θ by their model
/// upper bound (PredictorPolicy::Decision::model_upper; run the study with
/// StudyCell::exact_bounds, so that it is the model's bound for the state, not an early exit's
/// just below the setting's θ) and whether the person, on their true
/// path, had an impact with the robot doing what the GO committed it to. The settings run on the
/// same days and operators: a (share, day, operator, step) that several settings decided counts
/// once (the first setting's). The bounds are not set (workcell::set_bounds).
std::vector<workcell::CalibrationBin> calibration_counts(const StudyResult& result);

}  // namespace hrisk::sim
