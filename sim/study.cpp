// The experiment matrix of `hrisk simulate`: shares × settings × paired days, run in parallel,
// and its statistics over the days.
#include "sim/study.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "base/parallel_for.hpp"
#include "sim/policies.hpp"
#include "workcell/task_program.hpp"

namespace hrisk::sim {

std::string PolicySetting::family() const {
  switch (kind) {
    case PolicyKind::none: return "none";
    case PolicyKind::proximity: return "proximity";
    case PolicyKind::iso_ssm: return "iso_ssm";
    case PolicyKind::iso_ssm_measured: return "iso_ssm_measured";
    case PolicyKind::predictor: return "hrisk";
  }
  return "?";
}

std::string PolicySetting::label() const {
  switch (kind) {
    case PolicyKind::proximity: return fmt::format("proximity@{:.3g}m", knob);
    case PolicyKind::iso_ssm: return fmt::format("iso_ssm@{:.3g}mps", knob);
    case PolicyKind::predictor: return fmt::format("hrisk@{:g}", knob);
    default: return family();
  }
}

std::vector<PolicySetting> policy_settings(std::span<const double> proximity_ranges,
                                           std::span<const double> ssm_speeds, bool ssm_measured,
                                           std::span<const double> thresholds) {
  std::vector<PolicySetting> out{{PolicyKind::none, 0}};
  for (double r : proximity_ranges) out.push_back({PolicyKind::proximity, r});
  for (double v : ssm_speeds) out.push_back({PolicyKind::iso_ssm, v});
  if (ssm_measured) out.push_back({PolicyKind::iso_ssm_measured, 0});
  for (double t : thresholds) out.push_back({PolicyKind::predictor, t});
  return out;
}

double covered_distance_quantile(std::span<const SourcePath> paths, double dt, double duration,
                                 double quantile) {
  std::vector<double> d;
  const double lag = duration / dt;  // in samples
  for (const auto& path : paths) {
    const auto& p = path.points;
    if (p.size() < 2) continue;
    for (std::size_t j = 0;
         static_cast<double>(j) + lag <= static_cast<double>(p.size() - 1) + 1e-9; ++j) {
      const double u = static_cast<double>(j) + lag;
      const auto i = std::min(static_cast<std::size_t>(u), p.size() - 1);
      const double f = std::min(1.0, u - static_cast<double>(i));
      const Eigen::Vector2d end = i + 1 < p.size() ? ((1 - f) * p[i] + f * p[i + 1]) : p[i];
      d.push_back((end - p[j]).norm());
    }
  }
  if (d.empty()) return 0;
  // The empirical quantile, linear between order statistics.
  std::sort(d.begin(), d.end());
  const double h = quantile * static_cast<double>(d.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(h));
  if (i + 1 >= d.size()) return d.back();
  return d[i] + (h - static_cast<double>(i)) * (d[i + 1] - d[i]);
}

std::uint64_t plan_seed(std::uint64_t seed, std::size_t day) {
  // Days far apart in the seed space: day d of seed s never reuses day 0 of seed s + d.
  return seed + static_cast<std::uint64_t>(day) * 0x9E3779B97F4A7C15ull;
}
std::uint64_t operator_seed(std::uint64_t seed, std::size_t day) {
  return plan_seed(seed, day) + 1;
}

std::vector<double> StudyResult::impacts_per_day(std::size_t share, std::size_t setting) const {
  std::vector<double> v;
  for (std::size_t d = 0; d < days; ++d)
    v.push_back(static_cast<double>(run(share, setting, d).outcome.impacts_robot_moving));
  return v;
}

std::vector<double> StudyResult::halted_fraction(std::size_t share, std::size_t setting) const {
  std::vector<double> v;
  for (std::size_t d = 0; d < days; ++d) {
    const auto& o = run(share, setting, d).outcome;
    v.push_back(o.total_time > 0 ? o.halted_time / o.total_time : 0);
  }
  return v;
}

namespace {

std::unique_ptr<Policy> make_policy(const StudyCell& cell, const workcell::PlanarRobot& robot,
                                    const workcell::Plan& plan, const PolicySetting& s) {
  SsmParameters ssm = cell.ssm;
  switch (s.kind) {
    case PolicyKind::none: return std::make_unique<NoPolicy>();
    case PolicyKind::proximity: return std::make_unique<ProximityPolicy>(robot, s.knob);
    case PolicyKind::iso_ssm:
      ssm.human_speed = s.knob;
      return std::make_unique<SsmPolicy>(robot, ssm, false);
    case PolicyKind::iso_ssm_measured: return std::make_unique<SsmPolicy>(robot, ssm, true);
    case PolicyKind::predictor: {
      auto o = cell.predictor;
      o.halt_threshold = s.knob;
      return std::make_unique<PredictorPolicy>(*cell.transitions, robot, plan, *cell.scenario, o,
                                               cell.calibration, cell.exact_bounds,
                                               cell.tracker_sigma);
    }
  }
  throw std::logic_error("make_policy: unknown policy kind");
}

/// Simulates one run and keeps what the reports need.
StudyRun simulate_run(const StudyCell& cell, const workcell::Plan& plan,
                      std::span<const Operator> operators, const PolicySetting& setting,
                      const DayOptions& day, bool trace, const std::filesystem::path& record) {
  const workcell::PlanarRobot robot = cell.scenario->planar_robot();
  auto policy = make_policy(cell, robot, plan, setting);
  std::ofstream stream, decisions;
  const auto folder = record / setting.label();
  auto* recorded = dynamic_cast<PredictorPolicy*>(policy.get());
  if (!record.empty() && recorded) {
    std::filesystem::create_directories(folder);
    stream.open(folder / "stream.jsonl");
    decisions.open(folder / "decisions.jsonl");
    if (!stream || !decisions)
      throw std::runtime_error(fmt::format("cannot write {}", folder.string()));
    recorded->record(&stream, &decisions);
  }
  StudyRun run;
  const bool predictor = setting.kind == PolicyKind::predictor;
  std::vector<std::uint8_t> halted;
  const auto t0 = std::chrono::steady_clock::now();
  run.outcome = simulate_day(*cell.scenario, plan, operators, *policy, day,
                             trace || predictor ? &halted : nullptr);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (auto* p = dynamic_cast<const PredictorPolicy*>(policy.get())) {
    run.latencies_us = p->latencies_us();
    run.fail_safe_halts = p->fail_safe_halts();
    const workcell::Scenario& sc = *cell.scenario;
    const double horizon = static_cast<double>(sc.steps()) * sc.dt;
    for (auto d : p->decisions())
      if (!d.halt && !d.fail_safe && !d.no_velocity && d.step < halted.size() && !halted[d.step]) {
        d.committed_impact =
            impact_on_motion(sc, sc.motion(plan, d.robot), operators[d.operator_id], d.step,
                             horizon, day.substeps, day.robot_speed_threshold);
        run.decisions.push_back(d);
      }
  }
  if (trace) run.halted = std::move(halted);
  if (stream.is_open()) {
    recorded->record(nullptr, nullptr);
    stream.close();
    decisions.close();
    if (!stream || !decisions)
      throw std::runtime_error(fmt::format("cannot write {} (a full device?)", folder.string()));
  }
  return run;
}

}  // namespace

StudyResult run_study(const StudyCell& cell, std::span<const SourcePath> paths,
                      const StudyOptions& options) {
  const workcell::Scenario& sc = *cell.scenario;
  StudyResult r;
  r.fast_shares = options.fast_shares;
  r.settings = options.settings;
  r.days = options.days;
  r.steps = static_cast<std::size_t>(std::ceil(options.hours * 3600 / sc.dt - 1e-9));
  const std::vector<SourcePath> pool(paths.begin(), paths.end());  // schedule_operators' type
  for (std::size_t d = 0; d < r.days; ++d)
    r.operators.push_back(
        schedule_operators(pool, sc, r.steps, options.operators, operator_seed(options.seed, d)));
  std::vector<workcell::Plan> plans;  // share-major, one per day
  for (double share : r.fast_shares) {
    const auto program = workcell::with_fast_share(sc.program, share);
    if (!program)
      throw std::invalid_argument(fmt::format("fast share {} cannot be reached", share));
    for (std::size_t d = 0; d < r.days; ++d)
      plans.push_back(
          workcell::realize(*program, plan_seed(options.seed, d), options.hours * 3600 + 120));
  }
  DayOptions day = options.day;
  day.steps = r.steps;
  const std::size_t n_settings = r.settings.size(), total = plans.size() * n_settings;
  r.runs.resize(total);
  base::parallel_for(total, options.threads, [&](std::size_t i) {
    const std::size_t d = i % r.days, p = (i / r.days) % n_settings, s = i / (r.days * n_settings);
    DayOptions run_day = day;
    // The same tracker for every policy of a day (paired), another for each day.
    run_day.tracker_seed = operator_seed(options.seed, d) ^ 0x5DEECE66DULL;
    std::size_t reported = 0;
    if (options.progress)
      run_day.progress = [&](std::size_t done, std::size_t all) {
        if (done - reported >= 1000 || done == all) {
          options.progress(done - reported, total * r.steps);
          reported = done;
        }
      };
    r.runs[i] = simulate_run(cell, plans[s * r.days + d], r.operators[d], r.settings[p], run_day,
                             s == 0 && d == 0,
                             s == 0 && d == 0 ? options.record_dir : std::filesystem::path());
  });
  return r;
}

namespace {

std::vector<SweepDays> sweep_of(const StudyResult& r, std::size_t share, PolicyKind kind) {
  std::vector<SweepDays> sweep;
  for (std::size_t p = 0; p < r.settings.size(); ++p)
    if (r.settings[p].kind == kind)
      sweep.push_back(
          {r.settings[p].knob, r.impacts_per_day(share, p), r.halted_fraction(share, p)});
  return sweep;
}

}  // namespace

StudySummary summarize_study(const StudyResult& r, const BootstrapOptions& bootstrap) {
  const auto resamples = bootstrap_resamples(r.days, bootstrap);
  StudySummary out;
  for (std::size_t s = 0; s < r.fast_shares.size(); ++s) {
    for (std::size_t p = 0; p < r.settings.size(); ++p) {
      const auto impacts = r.impacts_per_day(s, p), halted = r.halted_fraction(s, p);
      out.settings.push_back({s, p, mean_over(impacts), mean_over(halted),
                              mean_interval(impacts, resamples, bootstrap.level),
                              mean_interval(halted, resamples, bootstrap.level)});
    }
    for (std::size_t t = 0; t < r.settings.size(); ++t) {
      if (r.settings[t].kind != PolicyKind::predictor) continue;
      const auto ti = r.impacts_per_day(s, t), th = r.halted_fraction(s, t);
      for (std::size_t p = 0; p < r.settings.size(); ++p) {
        if (p == t) continue;
        out.paired.push_back(
            {s, p, t, paired_bootstrap(r.impacts_per_day(s, p), ti, resamples, bootstrap.level),
             paired_bootstrap(r.halted_fraction(s, p), th, resamples, bootstrap.level)});
      }
      for (PolicyKind kind : {PolicyKind::proximity, PolicyKind::iso_ssm}) {
        const auto sweep = sweep_of(r, s, kind);
        if (sweep.empty()) continue;
        out.matched.push_back(
            {s, t, kind, matched_ratio(ti, th, sweep, resamples, bootstrap.level)});
      }
    }
  }
  return out;
}

double CalibrationBin::observed() const {
  return decisions ? static_cast<double>(impacts) / static_cast<double>(decisions)
                   : std::numeric_limits<double>::quiet_NaN();
}

std::vector<CalibrationBin> calibration_bins(int per_decade) {
  per_decade = std::max(1, per_decade);
  auto bin = [](double low, double high) {
    CalibrationBin b;
    b.low = low;
    b.high = high;
    return b;
  };
  std::vector<CalibrationBin> bins{bin(0, 1e-6)};
  for (int k = 0; k < 6 * per_decade; ++k)
    bins.push_back(bin(std::pow(10.0, -6 + static_cast<double>(k) / per_decade),
                       std::pow(10.0, -6 + static_cast<double>(k + 1) / per_decade)));
  bins.back().high = 1;
  return bins;
}

void add_to_calibration(std::vector<CalibrationBin>& bins, std::span<const Decision> decisions,
                        std::span<const ImpactEvent> impacts, std::size_t horizon) {
  for (const auto& d : decisions) {
    auto bin = std::find_if(bins.begin(), bins.end(),
                            [&](const CalibrationBin& b) { return d.upper < b.high; });
    if (bin == bins.end()) bin = std::prev(bins.end());  // upper = 1 (or above, rounding)
    ++bin->decisions;
    bin->sum_bad += d.bad;
    bin->sum_upper += d.upper;
    bin->impacts += d.committed_impact;
    bin->realized_impacts += std::any_of(impacts.begin(), impacts.end(), [&](const ImpactEvent& e) {
      return e.moving && e.operator_id == d.operator_id && e.step >= d.step &&
             e.step < d.step + horizon;
    });
  }
}

void finish_calibration(std::vector<CalibrationBin>& bins) {
  for (auto& b : bins) b.observed_ci = wilson_interval(b.impacts, b.decisions);
}

std::vector<workcell::CalibrationBin> calibration_counts(const StudyResult& r) {
  auto bins = workcell::calibration_bins();
  for (std::size_t s = 0; s < r.fast_shares.size(); ++s)
    for (std::size_t d = 0; d < r.days; ++d) {
      std::set<std::pair<std::size_t, std::size_t>> counted;  // (operator, step) of the day
      for (std::size_t p = 0; p < r.settings.size(); ++p) {
        if (r.settings[p].kind != PolicyKind::predictor) continue;
        for (const auto& dec : r.run(s, p, d).decisions) {
          if (!counted.emplace(dec.operator_id, dec.step).second) continue;
          auto bin = std::find_if(bins.begin(), bins.end(),
                                  [&](const auto& b) { return dec.model_upper < b.high; });
          if (bin == bins.end()) bin = std::prev(bins.end());
          ++bin->decisions;
          bin->impacts += dec.committed_impact;
        }
      }
    }
  return bins;
}

}  // namespace hrisk::sim
