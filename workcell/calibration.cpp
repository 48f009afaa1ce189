#include "workcell/calibration.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <boost/math/special_functions/beta.hpp>
#include <nlohmann/json.hpp>

#include "abstraction/abstraction_file.hpp"
#include "abstraction/detail/json_file.hpp"

namespace hrisk::workcell {

using nlohmann::json;

double Calibration::bound(double model_upper) const {
  if (!(model_upper >= 0 && model_upper <= 1)) return 1;  // NaN too
  for (const auto& b : bins)
    if (model_upper < b.high || &b == &bins.back()) return std::max(model_upper, b.bound);
  return 1;  // no bins: nothing is calibrated
}

double Calibration::model_threshold(double theta) const {
  // bound(u) = max(u, bound of u's bin) is non-decreasing in u (the bin bounds are), so the
  // set {u : bound(u) < θ} is an interval [0, t): t is the low edge of the first bin whose
  // bound reaches θ, or θ itself where u alone reaches it first.
  for (const auto& b : bins) {
    if (b.bound >= theta) return std::min(b.low, theta);
    if (theta <= b.high) return theta;  // within this bin only u itself can reach θ
  }
  return std::min(theta, 1.0);
}

std::vector<CalibrationBin> calibration_bins() {
  std::vector<CalibrationBin> bins{{0, 1e-6}};
  for (int k = -6; k < -1; ++k) bins.push_back({std::pow(10.0, k), std::pow(10.0, k + 1)});
  bins.push_back({0.1, 1});
  return bins;
}

double clopper_pearson_upper(std::size_t impacts, std::size_t decisions, double level) {
  if (decisions == 0 || impacts >= decisions) return 1;
  // The p with P(Binomial(n, p) ≤ k) = 1 − level: the level-quantile of Beta(k + 1, n − k).
  return boost::math::ibeta_inv(static_cast<double>(impacts) + 1,
                                static_cast<double>(decisions - impacts), level);
}

void set_bounds(std::vector<CalibrationBin>& bins, double confidence) {
  const double level =
      1 - (1 - confidence) / static_cast<double>(std::max<std::size_t>(1, bins.size()));
  double floor = 0;  // non-decreasing along the bins
  for (auto& b : bins) {
    floor = std::max(floor, clopper_pearson_upper(b.impacts, b.decisions, level));
    b.bound = floor;
  }
}

std::string calibration_json(const Calibration& c) {
  json bins = json::array();
  for (const auto& b : c.bins)
    bins.push_back({{"low", b.low},
                    {"high", b.high},
                    {"decisions", b.decisions},
                    {"impacts", b.impacts},
                    {"bound", b.bound}});
  json j = {{"format", "hrisk-calibration"},
            {"version", kCalibrationVersion},
            {"confidence", c.confidence},
            {"abstraction_checksum", fmt::format("{:016x}", c.abstraction_checksum)},
            {"tracker_sigma", c.tracker_sigma},
            {"scenario", c.scenario},
            {"source", c.source},
            {"bins", bins}};
  return j.dump(1) + "\n";
}

namespace {

using abstraction::detail::fail;
using abstraction::detail::field;
using abstraction::detail::number;

std::size_t count(const json& j, const std::string& path) {
  if (!j.is_number_unsigned())
    fail(path, fmt::format("expected a non-negative integer, found {}", j.dump()));
  return j.get<std::size_t>();
}

std::string text(const json& j, const std::string& path) {
  if (!j.is_string()) fail(path, fmt::format("expected a string, found {}", j.dump()));
  return j.get<std::string>();
}

Calibration read_calibration(const json& j) {
  if (text(field(j, "$", "format"), "$.format") != "hrisk-calibration")
    fail("$.format", "expected \"hrisk-calibration\"");
  const json& version = field(j, "$", "version");
  if (!version.is_number_integer() || version.get<long long>() != kCalibrationVersion)
    fail("$.version", fmt::format("expected {}, found {}", kCalibrationVersion, version.dump()));
  Calibration c;
  c.confidence = number(field(j, "$", "confidence"), "$.confidence");
  // The statement a calibrated bound carries (docs/prediction.md) is at 95 % at least.
  if (!(c.confidence >= 0.95 && c.confidence < 1))
    fail("$.confidence", fmt::format("must be in [0.95, 1) (found {})", c.confidence));
  const std::string sum = text(field(j, "$", "abstraction_checksum"), "$.abstraction_checksum");
  if (sum.size() != 16 ||
      !std::all_of(sum.begin(), sum.end(), [](unsigned char ch) { return std::isxdigit(ch); }))
    fail("$.abstraction_checksum", fmt::format("expected 16 hex digits, found \"{}\"", sum));
  c.abstraction_checksum = std::stoull(sum, nullptr, 16);
  if (j.contains("tracker_sigma")) {
    c.tracker_sigma = number(j["tracker_sigma"], "$.tracker_sigma");
    if (!(c.tracker_sigma >= 0 && c.tracker_sigma < 1))
      fail("$.tracker_sigma", fmt::format("must be in [0, 1) m (found {})", c.tracker_sigma));
  }
  c.scenario = text(field(j, "$", "scenario"), "$.scenario");
  c.source = text(field(j, "$", "source"), "$.source");
  const json& bins = field(j, "$", "bins");
  if (!bins.is_array() || bins.empty()) fail("$.bins", "expected a non-empty array of bins");
  for (std::size_t i = 0; i < bins.size(); ++i) {
    const std::string at = fmt::format("$.bins[{}]", i);
    CalibrationBin b;
    b.low = number(field(bins[i], at, "low"), at + ".low");
    b.high = number(field(bins[i], at, "high"), at + ".high");
    b.decisions = count(field(bins[i], at, "decisions"), at + ".decisions");
    b.impacts = count(field(bins[i], at, "impacts"), at + ".impacts");
    b.bound = number(field(bins[i], at, "bound"), at + ".bound");
    const double expected_low = i == 0 ? 0.0 : c.bins.back().high;
    if (b.low != expected_low)
      fail(at + ".low", fmt::format("expected {} (the bins cover [0, 1] without gaps), found {}",
                                    expected_low, b.low));
    if (!(b.high > b.low && b.high <= 1))
      fail(at + ".high", fmt::format("must be in ({}, 1] (found {})", b.low, b.high));
    if (b.impacts > b.decisions)
      fail(at + ".impacts", fmt::format("{} impacts in {} decisions", b.impacts, b.decisions));
    if (!(b.bound >= 0 && b.bound <= 1))
      fail(at + ".bound", fmt::format("must be in [0, 1] (found {})", b.bound));
    c.bins.push_back(b);
  }
  if (c.bins.back().high != 1)
    fail(fmt::format("$.bins[{}].high", c.bins.size() - 1),
         fmt::format("the last bin must end at 1 (found {})", c.bins.back().high));
  // The counts, not the stored bounds, are the evidence: a bound below what they give at the
  // stated confidence (a hand edit, or another rule) is refused.
  std::vector<CalibrationBin> recomputed = c.bins;
  set_bounds(recomputed, c.confidence);
  for (std::size_t i = 0; i < c.bins.size(); ++i)
    if (c.bins[i].bound < recomputed[i].bound * (1 - 1e-12))
      fail(fmt::format("$.bins[{}].bound", i),
           fmt::format("{} is below {}, what {} impacts in {} decisions give at confidence {} "
                       "(with the bins below it)",
                       c.bins[i].bound, recomputed[i].bound, c.bins[i].impacts, c.bins[i].decisions,
                       c.confidence));
  for (std::size_t i = 1; i < c.bins.size(); ++i)
    if (c.bins[i].bound < c.bins[i - 1].bound)
      fail(fmt::format("$.bins[{}].bound", i),
           fmt::format("must not be below the bin before it ({} < {})", c.bins[i].bound,
                       c.bins[i - 1].bound));
  return c;
}

}  // namespace

CalibrationLoad parse_calibration(const std::string& name, const std::string& text) {
  auto r = abstraction::detail::parse_json<Calibration>(name, text, read_calibration);
  return {std::move(r.value), std::move(r.diagnostic), std::move(r.error)};
}

CalibrationLoad load_calibration(const std::string& path) {
  constexpr std::size_t kMaxCalibrationBytes = std::size_t{1} << 20;  // ~1 KB per table
  auto r =
      abstraction::detail::load_json<Calibration>(path, kMaxCalibrationBytes, read_calibration);
  return {std::move(r.value), std::move(r.diagnostic), std::move(r.error)};
}

std::uint64_t abstraction_checksum(const abstraction::Abstraction& abstraction) {
  return abstraction::file_checksum(abstraction::abstraction_bytes(abstraction));
}

CalibrationLoad load_calibration_for(const std::string& path,
                                     const abstraction::Abstraction& abstraction,
                                     const std::string& abstraction_name) {
  CalibrationLoad r = load_calibration(path);
  if (!r.calibration) return r;
  const std::uint64_t own = abstraction_checksum(abstraction);
  if (r.calibration->abstraction_checksum != own) {
    r.diagnostic = Diagnostic{
        .message = fmt::format("$.abstraction_checksum: the table was made with the abstraction "
                               "{:016x}, not with {} ({:016x}); calibrate it again "
                               "(hrisk simulate --write-calibration)",
                               r.calibration->abstraction_checksum, abstraction_name, own),
        .file = path};
    r.error = headline(r.diagnostic);
    r.calibration.reset();
  }
  return r;
}

std::optional<std::string> tracker_mismatch(const Calibration& c, const std::string& path,
                                            double tracker_sigma) {
  if (c.tracker_sigma == tracker_sigma) return std::nullopt;
  return fmt::format(
      "{}: error: the calibration was made for a tracker noise of {} m and this run assumes {} m "
      "(--tracker-sigma): its bins were counted on other bounds; make one with the same noise",
      path, c.tracker_sigma, tracker_sigma);
}

}  // namespace hrisk::workcell
