#pragma once
// The calibration layer (issue 24, part 3): a table, made from a calibration set of tracks held
// apart from the motion model's fit, that turns the predictor's upper bound of a person's
// impact probability into a bound with a finite-sample confidence statement. docs/prediction.md
// says what it guarantees and what it assumes.
//
// The model's upper bounds u of GO decisions are binned (log-spaced decades); a bin holds n
// decisions of which k ended in an impact of that person with the robot doing what the GO
// committed it to. Its bound is the one-sided Clopper–Pearson upper limit of k / n at level
// 1 − α / B (Bonferroni over the B bins, so that all bins hold together with confidence 1 − α),
// made non-decreasing along the bins. A decision then uses bound(u) = max(u, bin bound of u):
// the larger of the model's claim and the calibration's. The table bins the model's bound run to
// the horizon (DecisionOptions::exact_bounds); online the early exit's bound is at least that,
// and bound() is non-decreasing, so a decision claims at least what its exact bound's bin says.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "diagnostics/diagnostic.hpp"

namespace hrisk::abstraction {
class Abstraction;
}

namespace hrisk::workcell {

/// The schema version written and read by this hrisk.
inline constexpr int kCalibrationVersion = 1;

/// One bin of model upper bounds [low, high) (the last includes 1).
struct CalibrationBin {
  double low = 0, high = 1;
  std::size_t decisions = 0;  ///< GO decisions of the calibration set with u in the bin
  std::size_t impacts = 0;    ///< of them, those followed by an impact of that person
  double bound = 1;           ///< the impact probability a decision with u in the bin claims
};

struct Calibration {
  double confidence = 0.95;  ///< 1 − α: every bin's bound holds together at this level
  /// XXH3-64 of the abstraction's bytes (abstraction::abstraction_bytes) the table was made
  /// with: a table applies to that abstraction only.
  std::uint64_t abstraction_checksum = 0;
  /// m, the tracker noise the predictor assumed when the table was made
  /// (DecisionOptions::tracker_sigma): the model bounds it bins were computed from that start,
  /// so the table applies to a rule that assumes the same (decide() halts otherwise). A file
  /// without the field was made with 0 (the point).
  double tracker_sigma = 0;
  std::string scenario;  ///< the scenario file it was made in (informative)
  std::string source;    ///< what made it (the command), informative
  std::vector<CalibrationBin> bins;

  /// The bound a decision uses for a model upper bound `model_upper`: max(model_upper, the
  /// bound of its bin); 1 for a value that is not a number in [0, 1].
  double bound(double model_upper) const;
  /// The least model upper bound whose bound() reaches `theta`, so that for u in [0, 1]:
  /// u < model_threshold(θ) ⇔ bound(u) < θ (0 when even u = 0 reaches θ).
  double model_threshold(double theta) const;
};

/// Log-spaced empty bins: [0, 1e-6), then one per decade up to [0.1, 1].
std::vector<CalibrationBin> calibration_bins();

/// The one-sided Clopper–Pearson upper limit of a binomial proportion with `impacts` successes
/// in `decisions` trials at confidence `level` (1 when decisions = 0).
double clopper_pearson_upper(std::size_t impacts, std::size_t decisions, double level);

/// Fills every bin's bound from its counts at `confidence` (simultaneous over the bins).
void set_bounds(std::vector<CalibrationBin>& bins, double confidence);

/// The JSON text of a calibration file (docs/file-formats.md).
std::string calibration_json(const Calibration& calibration);

/// Result of reading a calibration file: on error `calibration` is empty and `error` reads
/// `file: error: $.bins[2].bound: ...`.
struct CalibrationLoad {
  std::optional<Calibration> calibration;
  Diagnostic diagnostic;
  std::string error;  ///< headline(diagnostic); empty when loaded
};

/// Parses and checks a calibration file's text (schema, bins contiguous from 0 to 1, counts,
/// and every stored bound at least what its counts give: a hand-lowered bound is refused).
CalibrationLoad parse_calibration(const std::string& name, const std::string& text);
CalibrationLoad load_calibration(const std::string& path);

/// What a table records of the abstraction it was made with: XXH3-64 of its file's bytes.
std::uint64_t abstraction_checksum(const abstraction::Abstraction& abstraction);

/// load_calibration, and the table must have been made with `abstraction` (named
/// `abstraction_name` in the error): a calibration of another motion model, grid or version
/// says nothing about this one.
CalibrationLoad load_calibration_for(const std::string& path,
                                     const abstraction::Abstraction& abstraction,
                                     const std::string& abstraction_name);
/// Why the table at `path` cannot serve a rule that assumes `tracker_sigma` m of tracker noise
/// ("FILE: error: made for a tracker noise of 0 m, ..."), or nullopt when it can.
std::optional<std::string> tracker_mismatch(const Calibration& calibration, const std::string& path,
                                            double tracker_sigma);

}  // namespace hrisk::workcell
