#pragma once
// The working-day study's output folder (docs/simulate-output.md): the sweeps of the policies'
// knobs, the operators' provenance, and the CSV and JSON files written from a sim::StudyResult
// and its summary. `hrisk simulate` parses its options, loads the inputs, calls these, prints.
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "sim/matched.hpp"
#include "sim/operators.hpp"
#include "sim/study.hpp"
#include "workcell/robot.hpp"
#include "workcell/scenario.hpp"

namespace hrisk::sim {

/// How the proximity ranges, the SSM speeds and the thresholds are swept.
struct SweepOptions {
  std::optional<double> max_human_speed;  ///< m/s: reference range v T_stop, not the quantile
  double proximity_quantile = 0.999;      ///< of the distance covered in T_stop
  std::vector<double> proximity_ranges;   ///< m; empty: 0.25 … 1.5 × the reference range
  std::vector<double> ssm_speeds{0.4, 0.8, 1.2, 1.6, 2.0};  ///< m/s
  std::vector<double> thresholds{0.001, 0.01, 0.05, 0.1};
};

/// The sweeps and the policy settings.
struct Sweeps {
  double reference_range = 0;  ///< m, the paper's range
  std::string range_rule;      ///< how the reference range was chosen
  std::vector<double> ranges;  ///< m, sorted, the reference range among them
  std::vector<PolicySetting> settings;
};

/// The reference range (its quantile over `paths`, or v T_stop), the ranges swept and every
/// policy setting (speeds and thresholds sorted).
Sweeps make_sweeps(const SweepOptions& options, const workcell::Scenario& scenario,
                   std::span<const SourcePath> paths);

/// A file's path and SHA-256.
struct FileRecord {
  std::string path, sha256;
};

/// Where the operators came from, and the predictor's motion model they are compared with.
struct Provenance {
  std::vector<FileRecord> operator_tracks;      ///< --trajectories
  std::optional<FileRecord> operator_model;     ///< --model: operators simulated from it
  std::string operator_model_checksum;          ///< its motion_model_checksum
  std::set<std::string> operator_model_inputs;  ///< SHA-256 of the files it was fitted on
  std::string abstraction_checksum;             ///< the abstraction's motion_model_checksum
  std::string predictor_model;                  ///< its path; empty: not given (held out unknown)
  std::vector<FileRecord> training_files;       ///< the predictor's model's
};

/// Whether the operators are held out from the predictor's model: no operator track among the
/// model's training files (by SHA-256), and operators simulated from a model come from another
/// model fitted on other files. Null without a predictor model.
struct HeldOut {
  std::optional<bool> held_out;
  std::string reason;
};
HeldOut held_out(const Provenance& provenance);

/// What outcomes.json records of the run beside the results.
struct StudyRecord {
  std::string command, scenario, abstraction;  ///< the command line and its input files
  std::vector<std::string> trajectories;       ///< the operators' track files
  std::string model;                           ///< the operators' motion model
  std::size_t operator_paths = 0;              ///< paths in the operators' pool
  Provenance provenance;
  SweepOptions sweep;  ///< as given
  Sweeps sweeps;
  StudyOptions options;  ///< the study's (progress unused)
  BootstrapOptions bootstrap;
};

/// What write_study_outputs reports for the command's last lines.
struct StudyFiles {
  std::size_t predictions = 0;  ///< every predictor decision of every run
  double seconds = 0;           ///< wall time since `started`, as in outcomes.json
  /// The first failed write, "PATH: error: cannot write: ..."; null when all were written.
  std::optional<std::string> error;
};

/// Writes outcomes.csv/.json, summary.csv, paired.csv, matched.csv/.json, ratios.csv,
/// calibration.csv, prediction_times.csv, impacts.csv and trace.csv into `dir` (which must
/// exist), each atomically (a failed one leaves its old file as it was; StudyFiles::error).
/// `started`: when the run began (outcomes.json's runtime.seconds).
StudyFiles write_study_outputs(const std::filesystem::path& dir, const StudyRecord& record,
                               const StudyCell& cell, const workcell::PlanarRobot& robot,
                               const StudyResult& result, const StudySummary& summary,
                               std::chrono::steady_clock::time_point started);

/// A number for a CSV cell (fmt format `format`): empty when not finite.
std::string csv_number(double x, const char* format = "{:.6g}");
/// "above", "below" or "" for MatchedRatio::out_of_range.
const char* out_of_range_side(int out_of_range);

}  // namespace hrisk::sim
