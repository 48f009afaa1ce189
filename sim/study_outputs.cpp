#include "sim/study_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "base/output_file.hpp"
#include "workcell/task_program.hpp"

namespace hrisk::sim {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

/// The default sweep of the sensor's range, as factors of the reference range.
constexpr double kRangeFactors[] = {0.25, 0.5, 0.75, 1.0, 1.25, 1.5};

double quantile(std::vector<float> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(
      static_cast<double>(v.size() - 1), std::floor(q * static_cast<double>(v.size() - 1) + 0.5)));
  return v[i];
}

/// A number for JSON: null when not finite.
Json jnum(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }
Json jinterval(const Interval& i) { return Json::array({jnum(i.low), jnum(i.high)}); }

/// The first failed write of the folder's files; each file is written atomically
/// (base/output_file.hpp), so a failure leaves the old one as it was.
using WriteError = std::optional<std::string>;

void commit(base::OutputFile& file, WriteError& error) {
  if (auto e = file.commit(); e && !error) error = std::move(e);
}
void write_text(const fs::path& path, const std::string& text, WriteError& error) {
  if (auto e = base::write_file(path, text); e && !error) error = std::move(e);
}

std::size_t find_setting(const StudyResult& r, PolicyKind kind, double knob) {
  for (std::size_t p = 0; p < r.settings.size(); ++p)
    if (r.settings[p].kind == kind && std::abs(r.settings[p].knob - knob) < 1e-12) return p;
  return r.settings.size();
}

std::string knob_text(const PolicySetting& s) {
  return s.kind == PolicyKind::none || s.kind == PolicyKind::iso_ssm_measured
             ? std::string()
             : fmt::format("{:g}", s.knob);
}
Json knob_json(const PolicySetting& s) {
  return knob_text(s).empty() ? Json(nullptr) : Json(s.knob);
}

/// outcomes.csv and the per-run rows of outcomes.json.
Json write_outcomes(const fs::path& dir, const StudyResult& r, WriteError& error) {
  Json rows = Json::array();
  base::OutputFile csv(dir / "outcomes.csv");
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
        const bool pred = set.kind == PolicyKind::predictor;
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
  commit(csv, error);
  return rows;
}

/// summary.csv (each setting over the days) and paired.csv (each setting − the predictor).
Json write_summary(const fs::path& dir, const StudyResult& r, const StudySummary& sum,
                   WriteError& error) {
  Json settings = Json::array(), paired = Json::array();
  base::OutputFile csv(dir / "summary.csv");
  csv << "fast_share,policy,setting,knob,days,impacts_per_day,impacts_per_day_ci95_low,"
         "impacts_per_day_ci95_high,halted_fraction,halted_fraction_ci95_low,"
         "halted_fraction_ci95_high\n";
  for (const auto& x : sum.settings) {
    const auto& set = r.settings[x.setting];
    csv << fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", r.fast_shares[x.share], set.family(),
                       set.label(), knob_text(set), r.days, csv_number(x.impacts_per_day),
                       csv_number(x.impacts_ci.low), csv_number(x.impacts_ci.high),
                       csv_number(x.halted_fraction), csv_number(x.halted_ci.low),
                       csv_number(x.halted_ci.high));
    settings.push_back({{"fast_share", r.fast_shares[x.share]},
                        {"policy", set.family()},
                        {"setting", set.label()},
                        {"knob", knob_json(set)},
                        {"impacts_per_day", jnum(x.impacts_per_day)},
                        {"impacts_per_day_ci95", jinterval(x.impacts_ci)},
                        {"halted_fraction", jnum(x.halted_fraction)},
                        {"halted_fraction_ci95", jinterval(x.halted_ci)}});
  }
  base::OutputFile pcsv(dir / "paired.csv");
  pcsv << "fast_share,threshold,policy,setting,knob,impacts_difference,"
          "impacts_difference_ci95_low,impacts_difference_ci95_high,halted_difference,"
          "halted_difference_ci95_low,halted_difference_ci95_high\n";
  for (const auto& x : sum.paired) {
    const auto& set = r.settings[x.setting];
    const double theta = r.settings[x.predictor].knob;
    const auto& i = x.impacts;
    const auto& h = x.halted;
    pcsv << fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", r.fast_shares[x.share], theta,
                        set.family(), set.label(), knob_text(set), csv_number(i.mean_difference),
                        csv_number(i.difference.low), csv_number(i.difference.high),
                        csv_number(h.mean_difference), csv_number(h.difference.low),
                        csv_number(h.difference.high));
    paired.push_back({{"fast_share", r.fast_shares[x.share]},
                      {"threshold", theta},
                      {"setting", set.label()},
                      {"impacts_difference", jnum(i.mean_difference)},
                      {"impacts_difference_ci95", jinterval(i.difference)},
                      {"halted_difference", jnum(h.mean_difference)},
                      {"halted_difference_ci95", jinterval(h.difference)}});
  }
  commit(csv, error);
  commit(pcsv, error);
  return Json{{"settings", settings}, {"paired", paired}};
}

/// matched.json and matched.csv: the predictor at each θ against each baseline's sweep.
void write_matched(const fs::path& dir, const StudyResult& r, const StudySummary& sum,
                   WriteError& error) {
  Json rows = Json::array();
  base::OutputFile csv(dir / "matched.csv");
  csv << "fast_share,baseline,threshold,impacts_per_day,halted_fraction,baseline_halted_fraction,"
         "ratio,ratio_ci95_low,ratio_ci95_high,impacts_per_day_ci95_low,"
         "impacts_per_day_ci95_high,halted_fraction_ci95_low,halted_fraction_ci95_high,"
         "out_of_range,replicates_out_of_range\n";
  for (const auto& row : sum.matched) {
    const auto& m = row.matched;
    const std::string baseline = PolicySetting{row.baseline, 0}.family();
    const double theta = r.settings[row.predictor].knob;
    csv << fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.fast_shares[row.share], baseline, theta,
        csv_number(m.impacts_per_day), csv_number(m.halted_fraction),
        csv_number(m.baseline_halted_fraction), csv_number(m.ratio), csv_number(m.ratio_ci.low),
        csv_number(m.ratio_ci.high), csv_number(m.impacts_ci.low), csv_number(m.impacts_ci.high),
        csv_number(m.halted_ci.low), csv_number(m.halted_ci.high),
        out_of_range_side(m.out_of_range), csv_number(m.replicates_out_of_range, "{:.4f}"));
    rows.push_back(
        {{"fast_share", r.fast_shares[row.share]},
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
         {"out_of_range_side", m.out_of_range ? Json(out_of_range_side(m.out_of_range)) : Json()},
         {"replicates_out_of_range", m.replicates_out_of_range}});
  }
  commit(csv, error);
  write_text(dir / "matched.json", rows.dump(2) + "\n", error);
}

/// ratios.csv (Fig. 5): the predictor's halted time against the reference sensor's, both ways.
Json write_ratios(const fs::path& dir, const StudyResult& r, double reference_range,
                  const std::vector<Resample>& resamples, WriteError& error) {
  Json rows = Json::array();
  base::OutputFile csv(dir / "ratios.csv");
  csv << "fast_share,threshold,proximity_range_m,proximity_halted_s,hrisk_halted_s,"
         "hrisk_over_proximity,hrisk_over_proximity_ci95_low,hrisk_over_proximity_ci95_high,"
         "proximity_over_hrisk,proximity_over_hrisk_ci95_low,proximity_over_hrisk_ci95_high\n";
  const std::size_t prox = find_setting(r, PolicyKind::proximity, reference_range);
  for (std::size_t s = 0; s < r.fast_shares.size(); ++s)
    for (std::size_t p = 0; p < r.settings.size(); ++p) {
      if (r.settings[p].kind != PolicyKind::predictor || prox >= r.settings.size()) continue;
      const auto hp = r.halted_fraction(s, prox), hh = r.halted_fraction(s, p);
      const auto a = ratio_of_means(hh, hp, resamples, 0.95);
      const auto b = ratio_of_means(hp, hh, resamples, 0.95);
      const double day_s = r.run(s, p, 0).outcome.total_time;
      const double mp = mean_over(hp) * day_s, mh = mean_over(hh) * day_s;
      csv << fmt::format("{},{},{:.4f},{:.2f},{:.2f},{},{},{},{},{},{}\n", r.fast_shares[s],
                         r.settings[p].knob, reference_range, mp, mh, csv_number(a.ratio),
                         csv_number(a.ci.low), csv_number(a.ci.high), csv_number(b.ratio),
                         csv_number(b.ci.low), csv_number(b.ci.high));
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
  commit(csv, error);
  return rows;
}

/// impacts.csv (every impact, with the robot's speed: severity) and prediction_times.csv.
void write_events(const fs::path& dir, const StudyResult& r, double dt, WriteError& error) {
  base::OutputFile csv(dir / "impacts.csv");
  csv << "fast_share,day,policy,setting,knob,operator,source,step,t,relative_speed,robot_speed,"
         "halt_commanded,relative,moving\n";
  base::OutputFile lat(dir / "prediction_times.csv");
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
  commit(csv, error);
  commit(lat, error);
}

/// calibration.csv: the predictor's GO decisions binned by their upper bound, over the days.
void write_calibration(const fs::path& dir, const StudyResult& r, std::size_t horizon,
                       WriteError& error) {
  base::OutputFile csv(dir / "calibration.csv");
  csv << "fast_share,threshold,bin_low,bin_high,decisions,impacts,mean_bad,mean_upper,"
         "observed_frequency,observed_ci95_low,observed_ci95_high,realized_impacts\n";
  for (std::size_t s = 0; s < r.fast_shares.size(); ++s)
    for (std::size_t p = 0; p < r.settings.size(); ++p) {
      if (r.settings[p].kind != PolicyKind::predictor) continue;
      auto bins = calibration_bins();
      for (std::size_t d = 0; d < r.days; ++d) {
        const auto& run = r.run(s, p, d);
        add_to_calibration(bins, run.decisions, run.outcome.impact_events, horizon);
      }
      finish_calibration(bins);
      for (const auto& b : bins) {
        const double n = static_cast<double>(b.decisions);
        csv << fmt::format("{},{},{:g},{:g},{},{},{},{},{},{},{},{}\n", r.fast_shares[s],
                           r.settings[p].knob, b.low, b.high, b.decisions, b.impacts,
                           csv_number(b.sum_bad / n), csv_number(b.sum_upper / n),
                           csv_number(b.observed()), csv_number(b.observed_ci.low),
                           csv_number(b.observed_ci.high), b.realized_impacts);
      }
    }
  commit(csv, error);
}

/// trace.csv (Fig. 6): the operator of day 0 who spends the most steps within the robot's
/// reach, with each setting's halts at the first share. Returns that operator's index.
std::optional<std::size_t> write_trace(const fs::path& dir, const StudyResult& r,
                                       const workcell::Scenario& sc,
                                       const workcell::PlanarRobot& robot,
                                       const workcell::Plan& plan, WriteError& error) {
  const auto& operators = r.operators.front();
  std::optional<std::size_t> featured;
  std::size_t best = 0;
  const double reach = sc.robot.rho_max + robot.inflation();
  for (std::size_t i = 0; i < operators.size(); ++i) {
    std::size_t n = 0;
    for (const auto& p : operators[i].p) n += (p - sc.robot.base).norm() < reach;
    if (!featured || n > best) best = n, featured = i;
  }
  base::OutputFile csv(dir / "trace.csv");
  csv << "step,t,x,y,phase,robot_theta,robot_rho";
  for (const auto& set : r.settings) csv << ",halted:" << set.label();
  csv << "\n";
  if (!featured) {
    commit(csv, error);
    return featured;
  }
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
  commit(csv, error);
  return featured;
}

/// The run's constants for outcomes.json.
Json run_constants(const StudyRecord& o, const StudyCell& sc_cell, const StudyResult& r) {
  const auto& sc = *sc_cell.scenario;
  const StudyOptions& so = o.options;
  const Sweeps& sw = o.sweeps;
  Json j;
  j["command"] = o.command;
  j["scenario"] = o.scenario;
  j["abstraction"] = o.abstraction;
  j["seed"] = so.seed;
  j["days"] = r.days;
  j["day_seeds"] = Json::array();
  for (std::size_t d = 0; d < r.days; ++d)
    j["day_seeds"].push_back(
        {{"plan", plan_seed(so.seed, d)}, {"operators", operator_seed(so.seed, d)}});
  j["hours"] = so.hours;
  j["steps"] = r.steps;
  j["dt"] = sc.dt;
  j["horizon_steps"] = sc_cell.predictor.steps;
  j["relative_speed_threshold"] = sc.relative_speed_threshold;
  j["robot_speed_threshold"] = so.day.robot_speed_threshold;
  j["operators"] = {{"paths", o.operator_paths},
                    {"count_per_day", Json::array()},
                    {"arrivals_per_hour", so.operators.arrivals_per_hour},
                    {"approach_radius_m", so.operators.approach_radius},
                    {"entry_distance_m", so.operators.min_entry_distance},
                    {"trajectories", o.trajectories},
                    {"model", o.model}};
  for (const auto& day : r.operators) j["operators"]["count_per_day"].push_back(day.size());
  j["resume_after_steps"] = so.day.resume_after;
  j["braking_time_s"] = so.day.braking_time;
  j["decision_latency_s"] = so.day.decision_latency;
  j["resume_time_s"] = so.day.resume_time;
  j["substeps"] = so.day.substeps;
  j["proximity"] = {
      {"range_m", sw.reference_range}, {"range_rule", sw.range_rule}, {"ranges_m", sw.ranges}};
  const auto& ssm = sc_cell.ssm;
  j["iso_ssm"] = {
      {"human_speeds", o.sweep.ssm_speeds},           {"reaction_time", ssm.reaction_time},
      {"stopping_time", ssm.stopping_time},           {"stopping_distance", "v_r T_s / 2"},
      {"intrusion_distance", ssm.intrusion_distance}, {"human_uncertainty", ssm.human_uncertainty},
      {"robot_uncertainty", ssm.robot_uncertainty}};
  j["thresholds"] = o.sweep.thresholds;
  j["bootstrap"] = {
      {"replicates", o.bootstrap.replicates}, {"seed", o.bootstrap.seed}, {"level", 0.95}};
  return j;
}

Json cell_json(const workcell::Scenario& sc, const workcell::PlanarRobot& robot) {
  Json stations = Json::array();
  for (const auto& st : sc.program.stations) {
    const auto seg = robot.link(st.q);
    stations.push_back({{"name", st.name}, {"tip", {seg.tip.x(), seg.tip.y()}}});
  }
  return {{"workspace",
           {sc.workspace.x_min, sc.workspace.x_max, sc.workspace.y_min, sc.workspace.y_max}},
          {"base", {sc.robot.base.x(), sc.robot.base.y()}},
          {"reach", {sc.robot.rho_min, sc.robot.rho_max}},
          {"inflation_m", robot.inflation()},
          {"stations", stations}};
}

Json provenance_json(const Provenance& p) {
  Json out;
  out["operator_tracks"] = Json::array();
  for (const auto& f : p.operator_tracks)
    out["operator_tracks"].push_back({{"path", f.path}, {"sha256", f.sha256}});
  out["operator_model"] = p.operator_model ? Json{{"path", p.operator_model->path},
                                                  {"sha256", p.operator_model->sha256}}
                                           : Json(nullptr);
  out["abstraction_motion_model_checksum"] = p.abstraction_checksum;
  const HeldOut h = held_out(p);
  if (p.predictor_model.empty()) {
    out["predictor_model"] = nullptr;
  } else {
    Json inputs = Json::array();
    for (const auto& f : p.training_files)
      inputs.push_back({{"path", f.path}, {"sha256", f.sha256}});
    out["predictor_model"] = {{"path", p.predictor_model}, {"training_files", inputs}};
  }
  out["held_out"] = h.held_out ? Json(*h.held_out) : Json(nullptr);
  out["held_out_reason"] = h.reason;
  return out;
}

}  // namespace

std::string csv_number(double x, const char* f) {
  return std::isfinite(x) ? fmt::format(fmt::runtime(f), x) : std::string();
}

const char* out_of_range_side(int out_of_range) {
  return out_of_range > 0 ? "above" : out_of_range < 0 ? "below" : "";
}

Sweeps make_sweeps(const SweepOptions& o, const workcell::Scenario& sc,
                   std::span<const SourcePath> paths) {
  Sweeps s;
  if (o.max_human_speed) {
    s.reference_range = proximity_sensor_range(*o.max_human_speed, sc.stop_time);
    s.range_rule = fmt::format("{} m/s × T_stop", *o.max_human_speed);
  } else {
    s.reference_range = covered_distance_quantile(paths, sc.dt, sc.stop_time, o.proximity_quantile);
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
  s.settings = policy_settings(s.ranges, speeds, true, thetas);
  return s;
}

HeldOut held_out(const Provenance& p) {
  if (p.predictor_model.empty())
    return {std::nullopt, "unknown: give --predictor-model (the abstraction's motion model)"};
  std::set<std::string> training;
  for (const auto& f : p.training_files) training.insert(f.sha256);
  std::vector<std::string> shared;
  for (const auto& f : p.operator_tracks)
    if (training.count(f.sha256)) shared.push_back(f.path);
  bool own_model = false;
  if (p.operator_model) {
    own_model = p.operator_model_checksum == p.abstraction_checksum;
    for (const auto& h : p.operator_model_inputs) own_model = own_model || training.count(h) > 0;
  }
  return {shared.empty() && !own_model,
          !shared.empty() ? fmt::format("operator tracks in the model's training files: {}",
                                        fmt::join(shared, ", "))
          : own_model ? "operators simulated from the predictor's model or one fitted on its files"
                      : "no operator track among the model's training files"};
}

StudyFiles write_study_outputs(const fs::path& dir, const StudyRecord& record,
                               const StudyCell& cell, const workcell::PlanarRobot& robot,
                               const StudyResult& result, const StudySummary& summary,
                               std::chrono::steady_clock::time_point started) {
  const workcell::Scenario& sc = *cell.scenario;
  const StudyOptions& so = record.options;
  Json j = run_constants(record, cell, result);
  j["provenance"] = provenance_json(record.provenance);
  j["cell"] = cell_json(sc, robot);
  j["fast_shares"] = so.fast_shares;
  j["settings"] = Json::array();
  for (const auto& s : result.settings)
    j["settings"].push_back(
        {{"policy", s.family()}, {"setting", s.label()}, {"knob", knob_json(s)}});
  const workcell::Plan plan0 =
      workcell::realize(*workcell::with_fast_share(sc.program, so.fast_shares.front()),
                        plan_seed(so.seed, 0), so.hours * 3600 + 120);
  WriteError error;
  const auto featured = write_trace(dir, result, sc, robot, plan0, error);
  j["featured_operator"] = featured
                               ? Json{{"id", *featured},
                                      {"source", result.operators[0][*featured].source},
                                      {"enter_step", result.operators[0][*featured].enter_step}}
                               : Json(nullptr);
  j["outcomes"] = write_outcomes(dir, result, error);
  j["summary"] = write_summary(dir, result, summary, error);
  j["ratios"] = write_ratios(dir, result, record.sweeps.reference_range,
                             bootstrap_resamples(result.days, record.bootstrap), error);
  write_matched(dir, result, summary, error);
  write_events(dir, result, sc.dt, error);
  write_calibration(dir, result, cell.predictor.steps, error);
  StudyFiles files;
  for (const auto& run : result.runs) files.predictions += run.latencies_us.size();
  files.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  j["runtime"] = {
      {"seconds", files.seconds}, {"threads", so.threads}, {"predictions", files.predictions}};
  write_text(dir / "outcomes.json", j.dump(2) + "\n", error);
  files.error = std::move(error);
  return files;
}

}  // namespace hrisk::sim
