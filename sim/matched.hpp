#pragma once
// Statistics of the paired working days: bootstrap intervals over days and the comparison of
// policies at matched safety (issue 12, item 4).

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace hrisk::sim {

/// A two-sided interval; NaN ends when undefined (e.g. beyond a sweep).
struct Interval {
  double low = std::numeric_limits<double>::quiet_NaN();
  double high = std::numeric_limits<double>::quiet_NaN();
};

/// The percentile bootstrap over days.
struct BootstrapOptions {
  std::size_t replicates = 2000;  ///< B
  std::uint64_t seed = 1;         ///< std::mt19937_64
  double level = 0.95;
};

/// The resampled day indices of one replicate: n draws with replacement from [0, n).
using Resample = std::vector<std::size_t>;

/// B resamples of n days, from a std::mt19937_64 seeded with options.seed (53-bit uniforms, the
/// same on every platform). Every statistic of a study uses the same resamples, so that
/// settings compared on the same days stay paired inside each replicate.
std::vector<Resample> bootstrap_resamples(std::size_t n, const BootstrapOptions& options);

/// The mean of `values` over the days of `days` (all days when empty).
double mean_over(std::span<const double> values, std::span<const std::size_t> days = {});

/// The central `level` percentile interval of `replicates` (linear between order statistics;
/// infinite replicates stay infinite, so an end reaching them is infinite).
Interval percentile_interval(std::vector<double> replicates, double level);

/// The percentile bootstrap interval of the mean of `values` (one per day) over `resamples`.
Interval mean_interval(std::span<const double> values, std::span<const Resample> resamples,
                       double level);

/// Two settings on the same days: means, the mean paired difference a − b, and their
/// percentile bootstrap intervals (days resampled with replacement, the pair kept together).
struct PairedSummary {
  double mean_a = 0, mean_b = 0, mean_difference = 0;
  Interval a, b, difference;
};

/// `a` and `b` hold one value per day, the same days in the same order.
PairedSummary paired_bootstrap(std::span<const double> a, std::span<const double> b,
                               std::span<const Resample> resamples, double level);
/// The same with its own resamples.
PairedSummary paired_bootstrap(std::span<const double> a, std::span<const double> b,
                               const BootstrapOptions& options = {});

/// mean(a) / mean(b) on the same days, and its percentile bootstrap interval (each replicate
/// resamples the days once for both); NaN where mean(b) = 0.
struct RatioOfMeans {
  double ratio = std::numeric_limits<double>::quiet_NaN();
  Interval ci;
};
RatioOfMeans ratio_of_means(std::span<const double> a, std::span<const double> b,
                            std::span<const Resample> resamples, double level);

/// One setting of a baseline's sweep: its knob (sensor range, assumed human speed) and what it
/// achieved.
struct SweepPoint {
  double knob = 0;
  double impacts_per_day = 0;
  double halted_fraction = 0;
};

/// The baseline's halted fraction at a target impact rate, or why there is none.
struct MatchedHalted {
  double halted_fraction = std::numeric_limits<double>::quiet_NaN();
  /// The target is above the sweep's largest impact rate (+1: the baseline needs a smaller
  /// knob than swept) or below its smallest (−1: a larger one); 0 inside. NaN outside.
  int out_of_range = 0;
};

/// The baseline's monotone envelope: the sweep's points sorted by halted fraction (then impacts,
/// then knob), kept only where the impact rate falls below every point kept before it
/// (cumulative minimum = the Pareto front: no kept point has both more impacts and more halted
/// time than another point). When the sweep is monotone — impacts fall and halted time rises as
/// the knob grows — this is the sweep in knob order; noise that breaks it drops the dominated
/// points, which favours the baseline (it is credited with its best settings). Kept points have
/// strictly decreasing impacts and non-decreasing halted fractions.
std::vector<SweepPoint> monotone_envelope(std::span<const SweepPoint> sweep);

/// The baseline's halted fraction at `target_impacts` per day: linear interpolation in the
/// impact rate between the neighbouring points of monotone_envelope(sweep). Exactly at a
/// point's impact rate, that point's halted fraction. Outside the envelope's impact range the
/// result is NaN with out_of_range set (never extrapolated).
MatchedHalted halted_at_impacts(std::span<const SweepPoint> sweep, double target_impacts);

/// Per-day values of one baseline setting.
struct SweepDays {
  double knob = 0;
  std::vector<double> impacts;  ///< impacts per day (one per day)
  std::vector<double> halted;   ///< halted fraction (one per day)
};

/// The predictor at one θ against a baseline at matched safety.
struct MatchedRatio {
  double impacts_per_day = 0;  ///< predictor, mean over days
  double halted_fraction = 0;  ///< predictor, mean over days
  Interval impacts_ci, halted_ci;
  double baseline_halted_fraction = std::numeric_limits<double>::quiet_NaN();
  double ratio = std::numeric_limits<double>::quiet_NaN();  ///< predictor / baseline halted
  /// Bootstrap interval of the ratio. A replicate in which the target leaves the sweep counts
  /// as +∞ (above: the baseline would halt less than any swept setting, the ratio is larger)
  /// or −∞ (below: the ratio is smaller); an end that falls on such a replicate is NaN.
  Interval ratio_ci;
  int out_of_range = 0;                ///< of the point estimate, as MatchedHalted
  double replicates_out_of_range = 0;  ///< share of the replicates outside the sweep
};

/// The predictor's per-day impacts and halted fractions against the baseline's sweep, all on the
/// same days: each replicate resamples the days once and recomputes the predictor's means, every
/// sweep point's means, the envelope, the interpolation and the ratio.
MatchedRatio matched_ratio(std::span<const double> impacts, std::span<const double> halted,
                           std::span<const SweepDays> sweep, std::span<const Resample> resamples,
                           double level);

/// A binomial proportion's Wilson score interval at `level` (0 trials: [0, 1]).
Interval wilson_interval(std::size_t successes, std::size_t trials, double level = 0.95);

}  // namespace hrisk::sim
