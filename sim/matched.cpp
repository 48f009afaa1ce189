// Bootstrap over paired days and matched-safety interpolation. The percentile bootstrap is
// Efron & Tibshirani, "An Introduction to the Bootstrap" (1993), ch. 13; the Wilson interval is
// Wilson (1927), as in Brown, Cai & DasGupta, Statist. Sci. 16 (2001).
#include "sim/matched.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace hrisk::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// A uniform index in [0, n) from the top 53 bits (platform-independent).
std::size_t draw(std::mt19937_64& rng, std::size_t n) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return std::min(n - 1, static_cast<std::size_t>(u * static_cast<double>(n)));
}

/// The standard normal quantile at p in (0, 1), by bisection on erfc (exact to ~1e-15).
double normal_quantile(double p) {
  double lo = -40, hi = 40;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// Infinite interval ends (replicates beyond a sweep) are undefined.
Interval finite_or_nan(Interval i) {
  if (!std::isfinite(i.low)) i.low = kNaN;
  if (!std::isfinite(i.high)) i.high = kNaN;
  return i;
}

}  // namespace

std::vector<Resample> bootstrap_resamples(std::size_t n, const BootstrapOptions& options) {
  std::vector<Resample> out;
  if (n == 0) return out;
  std::mt19937_64 rng(options.seed);
  out.resize(options.replicates);
  for (auto& r : out) {
    r.resize(n);
    for (auto& d : r) d = draw(rng, n);
  }
  return out;
}

double mean_over(std::span<const double> values, std::span<const std::size_t> days) {
  double sum = 0;
  if (days.empty()) {
    for (double v : values) sum += v;
    return values.empty() ? kNaN : sum / static_cast<double>(values.size());
  }
  for (std::size_t d : days) sum += values[d];
  return sum / static_cast<double>(days.size());
}

Interval percentile_interval(std::vector<double> replicates, double level) {
  std::erase_if(replicates, [](double x) { return std::isnan(x); });
  if (replicates.empty()) return {};
  std::sort(replicates.begin(), replicates.end());
  auto at = [&](double q) {
    const double h = q * static_cast<double>(replicates.size() - 1);
    const auto i = static_cast<std::size_t>(std::floor(h));
    const double f = h - static_cast<double>(i);
    if (i + 1 >= replicates.size() || f == 0 || replicates[i] == replicates[i + 1])
      return replicates[i];
    if (!std::isfinite(replicates[i])) return replicates[i];
    if (!std::isfinite(replicates[i + 1])) return replicates[i + 1];
    return replicates[i] + f * (replicates[i + 1] - replicates[i]);
  };
  const double alpha = 1 - level;
  return {at(alpha / 2), at(1 - alpha / 2)};
}

Interval mean_interval(std::span<const double> values, std::span<const Resample> resamples,
                       double level) {
  std::vector<double> r;
  r.reserve(resamples.size());
  for (const auto& days : resamples) r.push_back(mean_over(values, days));
  return percentile_interval(std::move(r), level);
}

PairedSummary paired_bootstrap(std::span<const double> a, std::span<const double> b,
                               std::span<const Resample> resamples, double level) {
  if (a.size() != b.size()) throw std::invalid_argument("paired_bootstrap: unequal day counts");
  PairedSummary s;
  s.mean_a = mean_over(a);
  s.mean_b = mean_over(b);
  s.mean_difference = s.mean_a - s.mean_b;
  std::vector<double> difference(a.size());
  for (std::size_t d = 0; d < a.size(); ++d) difference[d] = a[d] - b[d];
  s.a = mean_interval(a, resamples, level);
  s.b = mean_interval(b, resamples, level);
  s.difference = mean_interval(difference, resamples, level);
  return s;
}

PairedSummary paired_bootstrap(std::span<const double> a, std::span<const double> b,
                               const BootstrapOptions& options) {
  return paired_bootstrap(a, b, bootstrap_resamples(a.size(), options), options.level);
}

RatioOfMeans ratio_of_means(std::span<const double> a, std::span<const double> b,
                            std::span<const Resample> resamples, double level) {
  if (a.size() != b.size()) throw std::invalid_argument("ratio_of_means: unequal day counts");
  auto ratio = [&](std::span<const std::size_t> days) {
    const double mb = mean_over(b, days);
    return mb != 0 ? mean_over(a, days) / mb : kNaN;
  };
  RatioOfMeans r;
  r.ratio = ratio({});
  std::vector<double> rep;
  rep.reserve(resamples.size());
  for (const auto& days : resamples) rep.push_back(ratio(days));
  r.ci = percentile_interval(std::move(rep), level);
  return r;
}

std::vector<SweepPoint> monotone_envelope(std::span<const SweepPoint> sweep) {
  std::vector<SweepPoint> sorted(sweep.begin(), sweep.end());
  std::erase_if(sorted, [](const SweepPoint& p) {
    return !std::isfinite(p.impacts_per_day) || !std::isfinite(p.halted_fraction);
  });
  std::sort(sorted.begin(), sorted.end(), [](const SweepPoint& x, const SweepPoint& y) {
    if (x.halted_fraction != y.halted_fraction) return x.halted_fraction < y.halted_fraction;
    if (x.impacts_per_day != y.impacts_per_day) return x.impacts_per_day < y.impacts_per_day;
    return x.knob < y.knob;
  });
  std::vector<SweepPoint> kept;
  for (const auto& p : sorted)
    if (kept.empty() || p.impacts_per_day < kept.back().impacts_per_day) kept.push_back(p);
  return kept;
}

MatchedHalted halted_at_impacts(std::span<const SweepPoint> sweep, double target_impacts) {
  const auto env = monotone_envelope(sweep);
  MatchedHalted m;
  if (env.empty() || std::isnan(target_impacts)) return m;
  // Impacts fall strictly along the envelope: front() has the most, back() the fewest.
  if (target_impacts > env.front().impacts_per_day) {
    m.out_of_range = 1;
    return m;
  }
  if (target_impacts < env.back().impacts_per_day) {
    m.out_of_range = -1;
    return m;
  }
  for (std::size_t i = 0; i < env.size(); ++i) {
    if (env[i].impacts_per_day == target_impacts) {
      m.halted_fraction = env[i].halted_fraction;
      return m;
    }
    if (env[i].impacts_per_day < target_impacts) {  // between env[i-1] and env[i]
      const auto& p = env[i - 1];
      const auto& q = env[i];
      const double f =
          (p.impacts_per_day - target_impacts) / (p.impacts_per_day - q.impacts_per_day);
      m.halted_fraction = p.halted_fraction + f * (q.halted_fraction - p.halted_fraction);
      return m;
    }
  }
  return m;  // unreachable: the range checks above bracket the target
}

namespace {

/// The predictor / baseline halted ratio on the days `days` (empty: all), ±∞ beyond the sweep.
struct RatioAt {
  double impacts, halted, baseline, ratio;
  int out_of_range;
};

RatioAt ratio_on(std::span<const double> impacts, std::span<const double> halted,
                 std::span<const SweepDays> sweep, std::span<const std::size_t> days) {
  RatioAt r{mean_over(impacts, days), mean_over(halted, days), kNaN, kNaN, 0};
  std::vector<SweepPoint> points;
  for (const auto& s : sweep)
    points.push_back({s.knob, mean_over(s.impacts, days), mean_over(s.halted, days)});
  const auto m = halted_at_impacts(points, r.impacts);
  r.out_of_range = m.out_of_range;
  r.baseline = m.halted_fraction;
  if (m.out_of_range != 0)
    r.ratio = m.out_of_range > 0 ? kInf : -kInf;
  else if (m.halted_fraction > 0)
    r.ratio = r.halted / m.halted_fraction;
  else
    r.ratio = r.halted > 0 ? kInf : kNaN;  // 0/0: both never halt
  return r;
}

}  // namespace

MatchedRatio matched_ratio(std::span<const double> impacts, std::span<const double> halted,
                           std::span<const SweepDays> sweep, std::span<const Resample> resamples,
                           double level) {
  for (const auto& s : sweep)
    if (s.impacts.size() != impacts.size() || s.halted.size() != impacts.size())
      throw std::invalid_argument("matched_ratio: the sweep is not on the predictor's days");
  MatchedRatio m;
  const RatioAt point = ratio_on(impacts, halted, sweep, {});
  m.impacts_per_day = point.impacts;
  m.halted_fraction = point.halted;
  m.baseline_halted_fraction = point.baseline;
  m.out_of_range = point.out_of_range;
  m.ratio = std::isfinite(point.ratio) ? point.ratio : kNaN;
  std::vector<double> ri, rh, rr;
  std::size_t outside = 0;
  for (const auto& days : resamples) {
    const RatioAt r = ratio_on(impacts, halted, sweep, days);
    ri.push_back(r.impacts);
    rh.push_back(r.halted);
    rr.push_back(r.ratio);
    outside += r.out_of_range != 0;
  }
  m.impacts_ci = percentile_interval(std::move(ri), level);
  m.halted_ci = percentile_interval(std::move(rh), level);
  m.ratio_ci = finite_or_nan(percentile_interval(std::move(rr), level));
  if (!resamples.empty())
    m.replicates_out_of_range =
        static_cast<double>(outside) / static_cast<double>(resamples.size());
  return m;
}

Interval wilson_interval(std::size_t successes, std::size_t trials, double level) {
  if (trials == 0) return {0, 1};
  const double n = static_cast<double>(trials);
  const double p = static_cast<double>(successes) / n;
  const double z = normal_quantile(1 - (1 - level) / 2);
  const double z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  // The ends are exactly 0 at no success and 1 at no failure (the formula rounds near them).
  return {successes == 0 ? 0.0 : std::max(0.0, centre - half),
          successes == trials ? 1.0 : std::min(1.0, centre + half)};
}

}  // namespace hrisk::sim
