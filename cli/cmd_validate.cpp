// hrisk validate: the abstraction against Monte Carlo simulation of the continuous model.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "abstraction/abstraction_file.hpp"
#include "abstraction/grid.hpp"
#include "abstraction/kernel.hpp"
#include "abstraction/motion_model_file.hpp"
#include "abstraction/motion_model_fit.hpp"
#include "abstraction/validate.hpp"
#include "abstraction/validate_report.hpp"
#include "base/output_file.hpp"
#include "cli/cli_options.hpp"
#include "cli/commands.hpp"
#include "cli/progress_bar.hpp"
#include "cli/scripts.hpp"

namespace hrisk::cli {

namespace {

namespace fs = std::filesystem;

struct ValidateArgs {
  std::string abstraction;
  std::string model;
  std::string pdf = "selected";
  std::size_t samples = 100000;
  std::string state = "0,0,1,0";
  std::size_t steps = 3;
  std::string region = "0.8,1.2,-0.2,0.2";
  std::uint64_t seed = 1;
  std::string sweep;
  std::string plot;
  std::string csv;
  double max_states = 2e7;
  bool json = false;
};

using Json = nlohmann::ordered_json;

/// A Monte Carlo estimate for --json: the probability, its 99 % interval, samples and time.
Json mc_json(const abstraction::MonteCarloProbability& mc) {
  return {{"probability", mc.probability},
          {"ci99", {mc.interval.low, mc.interval.high}},
          {"samples", mc.samples},
          {"time_s", mc.seconds}};
}

/// How many of n DTMC values may lie outside their 99 % MC intervals and still pass: the
/// smallest k with P(Binomial(n, 0.01) > k) <= 1 % (the rows' intervals taken as independent).
std::size_t allowed_outside(std::size_t n) {
  double term = std::pow(0.99, static_cast<double>(n)), cumulative = term;  // P(count = 0)
  std::size_t k = 0;
  while (cumulative < 0.99 && k < n) {
    term *= static_cast<double>(n - k) / static_cast<double>(k + 1) * (0.01 / 0.99);
    cumulative += term;
    ++k;
  }
  return k;
}

bool one_step_passes(const abstraction::OneStepComparison& one) {
  return one.outside_interval <= allowed_outside(one.rows.size());
}

/// The region's verdict: the DTMC's interval [probability, probability + truncation] meets the
/// MC's 99 % interval.
bool region_passes(const abstraction::RegionProbability& dtmc,
                   const abstraction::MonteCarloProbability& mc) {
  return dtmc.probability <= mc.interval.high &&
         dtmc.probability + dtmc.truncation >= mc.interval.low;
}

/// The one-step comparison for --json (every row, not only the first 15 the text shows).
Json one_step_json(const abstraction::Grid& g, const abstraction::OneStepComparison& one) {
  const auto& c = one.state;
  Json j;
  j["cell"] = {c.px, c.py, c.vx, c.vy, c.ax, c.ay};
  j["centre"] = {g.position_centre(c.px), g.position_centre(c.py), g.velocity_centre(c.vx),
                 g.velocity_centre(c.vy), g.accel_centre(c.ax),    g.accel_centre(c.ay)};
  j["samples"] = one.samples;
  j["z"] = one.z;
  auto& rows = j["rows"] = Json::array();
  for (const auto& r : one.rows)
    rows.push_back(
        {{"dp", {r.dpx, r.dpy}},
         {"v", {r.vx, r.vy}},
         {"a", {r.ax, r.ay}},
         {"dtmc", r.dtmc},
         {"mc", r.mc},
         {"mc_ci99", {r.mc_interval.low, r.mc_interval.high}},
         {"abs_error", std::abs(r.dtmc - r.mc)},
         {"outside_interval", r.dtmc < r.mc_interval.low || r.dtmc > r.mc_interval.high}});
  j["successors"] = one.rows.size();
  j["max_abs_error"] = one.max_abs_error;
  j["outside_interval"] = one.outside_interval;
  j["expected_outside_interval"] = 0.01 * static_cast<double>(one.rows.size());
  j["allowed_outside_interval"] = allowed_outside(one.rows.size());
  j["verdict"] = one_step_passes(one) ? "pass" : "fail";
  j["dtmc_truncation"] = one.dtmc_truncation;
  j["mc_truncation"] = one.mc_truncation;
  j["inconsistent"] = one.inconsistent;
  j["dtmc_time_s"] = one.dtmc_seconds;
  j["mc_time_s"] = one.mc_seconds;
  return j;
}

/// The one-step comparison as text (the first 15 rows).
void print_one_step(const abstraction::Grid& g, const abstraction::CellState& cell,
                    const abstraction::OneStepComparison& one, std::size_t samples) {
  std::cout << fmt::format(
      "one step from cell P=({}, {}) V=({}, {}) A=({}, {}) [centre x={:.4g} y={:.4g} vx={:.4g} "
      "vy={:.4g} ax={:.4g} ay={:.4g}], dx = {} m, dt = {} s{}, {} samples, 99% Wilson "
      "intervals\n",
      cell.px, cell.py, cell.vx, cell.vy, cell.ax, cell.ay, g.position_centre(cell.px),
      g.position_centre(cell.py), g.velocity_centre(cell.vx), g.velocity_centre(cell.vy),
      g.accel_centre(cell.ax), g.accel_centre(cell.ay), g.dx(), g.dt(),
      g.aligned() ? ""
                  : fmt::format(", dv = {} dx/dt, da = {} dx/dt^2", g.dv_factor(), g.da_factor()),
      samples);
  // On the aligned grid P' - P = V' = V + A': only A' is shown.
  const bool full = !g.aligned();
  std::cout << (full ? fmt::format("{:>5} {:>5} {:>5} {:>5} ", "dp x", "dp y", "v'x", "v'y") : "")
            << fmt::format("{:>5} {:>5}  {:>12} {:>12} {:>12} {:>12} {:>10}\n", "a'x", "a'y",
                           "DTMC", "MC", "MC low", "MC high", "|diff|");
  const std::size_t show = std::min<std::size_t>(one.rows.size(), 15);
  for (std::size_t i = 0; i < show; ++i) {
    const auto& r = one.rows[i];
    std::cout << (full ? fmt::format("{:>5} {:>5} {:>5} {:>5} ", r.dpx, r.dpy, r.vx, r.vy) : "")
              << fmt::format("{:>5} {:>5}  {:>12.6g} {:>12.6g} {:>12.6g} {:>12.6g} {:>10.3g}{}\n",
                             r.ax, r.ay, r.dtmc, r.mc, r.mc_interval.low, r.mc_interval.high,
                             std::abs(r.dtmc - r.mc),
                             r.dtmc < r.mc_interval.low || r.dtmc > r.mc_interval.high ? " *" : "");
  }
  if (show < one.rows.size())
    std::cout << fmt::format("  ... {} more rows\n", one.rows.size() - show);
  std::cout << fmt::format(
      "successors {}: max |DTMC - MC| = {:.3g}; {} of {} DTMC values outside the MC interval "
      "(about {:.1f} expected by chance); epsilon {:.3g} (MC beyond the bounds: {:.3g}); "
      "{} samples off their acceleration's cell (rounding); DTMC {:.3g} s, MC {:.3g} s\n",
      one.rows.size(), one.max_abs_error, one.outside_interval, one.rows.size(),
      0.01 * one.rows.size(), one.dtmc_truncation, one.mc_truncation, one.inconsistent,
      one.dtmc_seconds, one.mc_seconds);
  const std::size_t allowed = allowed_outside(one.rows.size());
  std::cout << fmt::format(
      "one step: {}: {} of {} DTMC values outside their 99% MC interval ({} {}: more than {} "
      "happen by chance with probability below 1%)\n",
      one_step_passes(one) ? "PASS" : "FAIL", one.outside_interval, one.rows.size(),
      one_step_passes(one) ? "at most" : "more than", allowed, allowed);
}

/// P(F<=m region) for --json.
Json region_json(std::size_t steps, const abstraction::Box& region,
                 const abstraction::RegionProbability& dtmc,
                 const abstraction::MonteCarloProbability& mc) {
  return {{"steps", steps},
          {"box_m", {region.x_min, region.x_max, region.y_min, region.y_max}},
          {"dtmc",
           {{"probability", dtmc.probability},
            {"upper", dtmc.probability + dtmc.truncation},
            {"unexpanded", dtmc.unexpanded},
            {"states", dtmc.states},
            {"time_s", dtmc.seconds}}},
          {"mc", mc_json(mc)},
          {"abs_error", std::abs(dtmc.probability - mc.probability)},
          {"time_ratio", mc.seconds / std::max(dtmc.seconds, 1e-9)},
          {"verdict", region_passes(dtmc, mc) ? "pass" : "fail"}};
}

/// P(F<=m region) as text.
void print_region(std::size_t steps, const abstraction::Box& region,
                  const abstraction::RegionProbability& dtmc,
                  const abstraction::MonteCarloProbability& mc, std::size_t samples) {
  std::cout << fmt::format(
      "\nP(F<={} region [{}, {}) x [{}, {})) from the cell centre:\n  DTMC [{:.6g}, {:.6g}] "
      "({} states, {:.3g} s{})\n  MC    {:.6g} in [{:.6g}, {:.6g}] (99%, {} samples, {:.3g} "
      "s)\n  |DTMC - MC| = {:.3g}; MC time / DTMC time = {:.3g}\n",
      steps, region.x_min, region.x_max, region.y_min, region.y_max, dtmc.probability,
      dtmc.probability + dtmc.truncation, dtmc.states, dtmc.seconds,
      dtmc.unexpanded > 0 ? fmt::format(", {:.3g} unexpanded", dtmc.unexpanded) : "",
      mc.probability, mc.interval.low, mc.interval.high, samples, mc.seconds,
      std::abs(dtmc.probability - mc.probability), mc.seconds / std::max(dtmc.seconds, 1e-9));
  const double upper = dtmc.probability + dtmc.truncation;
  if (region_passes(dtmc, mc))
    std::cout << fmt::format(
        "region: PASS: the DTMC interval [{:.6g}, {:.6g}] meets the MC 99% interval [{:.6g}, "
        "{:.6g}]\n",
        dtmc.probability, upper, mc.interval.low, mc.interval.high);
  else
    std::cout << fmt::format(
        "region: FAIL: the DTMC interval [{:.6g}, {:.6g}] misses the MC 99% interval [{:.6g}, "
        "{:.6g}] by {:.3g}: the abstraction's error at this grid is larger than the sampling "
        "error (a finer grid, or --sweep-dx to see how it shrinks)\n",
        dtmc.probability, upper, mc.interval.low, mc.interval.high,
        dtmc.probability > mc.interval.high ? dtmc.probability - mc.interval.high
                                            : mc.interval.low - upper);
}

/// The grid study for --json.
Json grid_study_json(const abstraction::GridStudyReport& study) {
  Json j = {{"mc", mc_json(study.mc)}, {"rows", Json::array()}};
  for (const auto& r : study.rows)
    j["rows"].push_back(
        {{"dx_m", r.dx},
         {"cell",
          {r.initial.px, r.initial.py, r.initial.vx, r.initial.vy, r.initial.ax, r.initial.ay}},
         {"dtmc", r.dtmc.probability},
         {"dtmc_upper", r.dtmc.probability + r.dtmc.truncation},
         {"unexpanded", r.dtmc.unexpanded},
         {"abs_error", std::abs(r.dtmc.probability - study.mc.probability)},
         {"kernels", r.kernels},
         {"states", r.dtmc.states},
         {"build_time_s", r.build_seconds},
         {"dtmc_time_s", r.dtmc.seconds}});
  return j;
}

/// The grid study as text.
void print_grid_study(std::size_t steps, const std::vector<double>& st,
                      const abstraction::GridStudyReport& study, std::size_t samples) {
  const auto& mc0 = study.mc;
  std::cout << fmt::format(
      "\ngrid study: P(F<={} region) from x={} y={} vx={} vy={}; MC from the exact state: "
      "{:.6g} in [{:.6g}, {:.6g}] ({} samples, {:.3g} s)\n",
      steps, st[0], st[1], st[2], st[3], mc0.probability, mc0.interval.low, mc0.interval.high,
      samples, mc0.seconds);
  std::cout << fmt::format("{:>8} {:>12} {:>12} {:>10} {:>9} {:>9} {:>9} {:>8}\n", "dx", "DTMC",
                           "DTMC+eps", "|D-MC|", "kernels", "build s", "DTMC s", "states");
  for (const auto& r : study.rows)
    std::cout << fmt::format("{:>8} {:>12.6g} {:>12.6g} {:>10.3g} {:>9} {:>9.3g} {:>9.3g} {:>8}\n",
                             r.dx, r.dtmc.probability, r.dtmc.probability + r.dtmc.truncation,
                             std::abs(r.dtmc.probability - mc0.probability), r.kernels,
                             r.build_seconds, r.dtmc.seconds, r.dtmc.states);
}

/// --csv and --plot of the grid study; false on an error (printed).
bool write_grid_study(const ValidateArgs& a, const abstraction::GridStudyReport& study) {
  std::string csv_path = a.csv;
  if (csv_path.empty() && !a.plot.empty())
    csv_path =
        (fs::temp_directory_path() / fmt::format("hrisk_grid_study_{}.csv", getpid())).string();
  if (!csv_path.empty()) {
    if (auto e = base::write_file(csv_path, abstraction::grid_study_csv(study))) {
      std::cerr << *e << "\n";
      return false;
    }
  }
  if (a.plot.empty()) return true;
  const auto e = draw_plot("plot_grid_study.py", a.plot, {csv_path});
  std::error_code ec;
  if (a.csv.empty()) fs::remove(csv_path, ec);
  if (e) {
    std::cerr << *e << "\n";
    return false;
  }
  if (!a.json) std::cout << "wrote " << a.plot << "\n";
  return true;
}

constexpr std::size_t kMaxSamples = 1'000'000'000;   // Monte Carlo: about 10 min a step
constexpr double kMinDx = 1e-4, kMaxDx = 100;        // m, as hrisk abstract --dx
constexpr double kStateBounds[] = {1e4, 100, 1000};  // |position| m, |velocity| m/s, |a| m/s^2

/// Refuses a horizon whose DTMC exploration would store more than `limit` states.
bool horizon_fits(double successors_per_kernel, double stored, std::size_t steps, double limit,
                  const std::string& where) {
  if (stored <= limit) return true;
  std::cerr << fmt::format(
      "error: P(F<={} region){} on the DTMC would store about {:.3g} states ({:.3g} successors "
      "per kernel, to the power of each step but the last); the limit is {:g} (--max-states); "
      "use fewer --steps or raise --max-states (about 100 bytes and 1 us per state)\n",
      steps, where, stored, successors_per_kernel, limit);
  return false;
}

bool parse_list(const std::string& text, std::vector<double>& out) {
  out.clear();
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v)) return false;
    out.push_back(v);
  }
  return !out.empty();
}

/// The grid study's cost at each dx, checked before anything runs (its states, then its build's
/// memory against what is available).
bool sweep_fits(const abstraction::Abstraction& abs, const models::HumanMotionParameters& params,
                const std::vector<double>& dxs, std::size_t steps, double max_states) {
  const double memory = available_memory();
  for (double dx : dxs) {
    const auto e = abstraction::estimate_grid_study(abs, params, dx, steps, max_states);
    if (!horizon_fits(e.successors_per_kernel, e.stored_states, steps, max_states,
                      fmt::format(" of the grid study at dx = {} m", dx)))
      return false;
    if (e.build && memory > 0 && static_cast<double>(e.build->peak_bytes) > memory) {
      std::cerr << fmt::format(
          "error: --sweep-dx {}: the abstraction at this dx needs up to {} ({} kernels) but {} "
          "are available; use a coarser dx\n",
          dx, bytes_text(static_cast<double>(e.build->peak_bytes)), e.build->kernels,
          bytes_text(memory));
      return false;
    }
  }
  return true;
}

/// --state and --region, checked; false on an error (printed).
bool parse_state_region(const ValidateArgs& a, std::vector<double>& st, std::vector<double>& rg) {
  if (!parse_list(a.state, st) || (st.size() != 4 && st.size() != 6)) {
    std::cerr << "error: --state must be x,y,vx,vy or x,y,vx,vy,ax,ay (m, m/s, m/s^2)\n";
    return false;
  }
  if (!parse_list(a.region, rg) || rg.size() != 4 || !(rg[0] < rg[1]) || !(rg[2] < rg[3])) {
    std::cerr << "error: --region must be x_min,x_max,y_min,y_max with min < max (m)\n";
    return false;
  }
  // Cells are ints: positions, velocities and accelerations far beyond any grid would overflow
  // them (the velocity and acceleration cells are then checked against the grid).
  for (std::size_t i = 0; i < st.size(); ++i)
    if (!(std::abs(st[i]) <= kStateBounds[i / 2])) {
      std::cerr << fmt::format(
          "error: --state: |x|, |y| must be <= {:g} m, |vx|, |vy| <= {:g} m/s, |ax|, |ay| <= "
          "{:g} m/s^2 (found {})\n",
          kStateBounds[0], kStateBounds[1], kStateBounds[2], st[i]);
      return false;
    }
  for (double r : rg)
    if (!(std::abs(r) <= kStateBounds[0])) {
      std::cerr << fmt::format("error: --region: every bound must be within +-{:g} m (found {})\n",
                               kStateBounds[0], r);
      return false;
    }
  return true;
}

/// --sweep-dx, checked with the grid study's cost; false on an error (printed).
bool parse_sweep(const ValidateArgs& a, const abstraction::Abstraction& abs,
                 const models::HumanMotionParameters& params, std::vector<double>& dxs) {
  if (!a.sweep.empty()) {
    if (!parse_list(a.sweep, dxs)) {
      std::cerr << "error: --sweep-dx must be a comma list of cell sizes (m)\n";
      return false;
    }
    for (double d : dxs)
      if (!(d >= kMinDx && d <= kMaxDx)) {
        std::cerr << fmt::format(
            "error: --sweep-dx: every dx must be in [{:g}, {:g}] m (found {})\n", kMinDx, kMaxDx,
            d);
        return false;
      }
    if (!sweep_fits(abs, params, dxs, a.steps, a.max_states)) return false;
  } else if (!a.plot.empty()) {
    std::cerr << "error: --plot needs --sweep-dx\n";
    return false;
  }
  return true;
}

/// Refuses a --csv or --plot that is an input (or the two the same file); false on an error
/// (printed).
bool check_outputs(const ValidateArgs& a) {
  std::vector<fs::path> inputs{a.abstraction, a.model};
  std::optional<std::string> e;
  for (const std::string& out : {a.csv, a.plot}) {
    if (!e && !out.empty()) e = base::output_is_input(out, inputs);
    inputs.emplace_back(out);
  }
  if (e) std::cerr << *e << "\n";
  return !e;
}

int run_validate(const ValidateArgs& a) {
  if (!check_outputs(a)) return 1;
  const auto t_load = std::chrono::steady_clock::now();
  const abstraction::AbstractionLoad abs_load = abstraction::load_abstraction(a.abstraction);
  if (!abs_load.abstraction) {
    std::cerr << abs_load.error << "\n";
    return 1;
  }
  const double load_ms =
      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t_load).count();
  if (!a.json)
    std::cout << fmt::format("loaded {} ({} kernels, {} successors) in {:.2f} ms\n", a.abstraction,
                             abs_load.abstraction->num_kernels(),
                             abs_load.abstraction->num_successors(), load_ms);
  const abstraction::Abstraction& abs = *abs_load.abstraction;
  const abstraction::Grid& g = abs.grid();
  Json doc;
  doc["abstraction"] = {{"file", a.abstraction},
                        {"kernels", abs.num_kernels()},
                        {"successors", abs.num_successors()},
                        {"load_time_ms", load_ms}};
  doc["model"] = a.model;
  doc["pdf"] = a.pdf;
  doc["grid"] = {{"dx_m", g.dx()},
                 {"dt_s", g.dt()},
                 {"dv_factor", g.dv_factor()},
                 {"da_factor", g.da_factor()}};
  doc["seed"] = a.seed;
  const abstraction::MotionModelLoad loaded = abstraction::load_motion_model(a.model);
  if (!loaded.model) {
    std::cerr << loaded.error << "\n";
    return 1;
  }
  const abstraction::PdfChoice choice = a.pdf == "gaussian"  ? abstraction::PdfChoice::gaussian
                                        : a.pdf == "kernels" ? abstraction::PdfChoice::kernels
                                                             : abstraction::PdfChoice::selected;
  models::HumanMotionParameters params = abstraction::to_parameters(loaded.model->fit, choice);
  if (auto e = abstraction::check_motion_model(abs, params, a.abstraction, a.model)) {
    std::cerr << *e << "\n";
    return 1;
  }
  if (std::abs(params.dt - g.dt()) > 1e-9 * std::max(1.0, g.dt()))
    std::cerr << fmt::format(
        "warning: {} was fitted at dt = {} s, the abstraction uses dt = {} s; the Monte Carlo "
        "runs the model at the abstraction's dt (the same pdfs per step), as the DTMC does\n",
        a.model, params.dt, g.dt());
  params.dt = g.dt();

  std::vector<double> st, rg;
  if (!parse_state_region(a, st, rg)) return 1;
  const double per_kernel = abstraction::successors_per_kernel(abs);
  if (!horizon_fits(per_kernel, abstraction::stored_states(std::max(1.0, per_kernel), a.steps),
                    a.steps, a.max_states, ""))
    return 1;
  // The grid study's values are checked before anything runs.
  std::vector<double> dxs;
  if (!parse_sweep(a, abs, params, dxs)) return 1;
  const abstraction::Box region{rg[0], rg[1], rg[2], rg[3]};
  doc["state"] = st;
  const abstraction::ValidationStart start = abstraction::validation_start(abs, st);
  const abstraction::CellState& cell = start.cell;
  if (!start.in_grid) {
    std::cerr << fmt::format(
        "error: the state's cell (v cell ({}, {}), a cell ({}, {})) is outside the abstraction's "
        "grid (|v| <= {} m/s, |a_x|, |a_y| <= {:.4g} m/s^2)\n",
        cell.vx, cell.vy, cell.ax, cell.ay, g.spec().max_speed, (g.accel_radius() + 0.5) * g.da());
    return 1;
  }
  abstraction::ValidationRequest request;
  request.samples = a.samples;
  request.steps = a.steps;
  request.region = region;
  request.seed = a.seed;
  request.sweep_dx = dxs;
  ProgressBar progress;
  request.progress = progress.callback();
  const auto on_part = [&](abstraction::ValidationPart part,
                           const abstraction::ValidationReport& r) {
    progress.finish();
    switch (part) {
      case abstraction::ValidationPart::one_step:
        doc["one_step"] = one_step_json(g, r.one_step);
        if (!a.json) print_one_step(g, cell, r.one_step, a.samples);
        break;
      case abstraction::ValidationPart::region:
        doc["region"] = region_json(a.steps, region, r.dtmc, r.mc);
        if (!a.json) print_region(a.steps, region, r.dtmc, r.mc, a.samples);
        doc["grid_study"] = nullptr;
        break;
      case abstraction::ValidationPart::grid_study:
        doc["grid_study"] = grid_study_json(*r.grid_study);
        if (!a.json) print_grid_study(a.steps, st, *r.grid_study, a.samples);
        break;
    }
  };
  const abstraction::ValidationReport report =
      abstraction::validate_abstraction(abs, params, start, request, on_part);
  if (report.grid_study && !write_grid_study(a, *report.grid_study)) return 1;
  if (a.json) std::cout << doc.dump(2) << "\n";
  return 0;
}

}  // namespace

void register_validate(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ValidateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "validate", "Compare the abstraction with Monte Carlo simulation of the continuous model");
  cmd->add_option("abstraction", args->abstraction, "Abstraction file (.hra)")->required();
  cmd->add_option("--model", args->model, "The motion-model.json it was built from")->required();
  cmd->add_option("--pdf", args->pdf, "Which fitted pdfs (as given to 'hrisk abstract')")
      ->check(CLI::IsMember({"selected", "gaussian", "kernels"}))
      ->capture_default_str();
  cmd->add_option("--samples", args->samples, "Monte Carlo samples")
      ->check(integer_in(1, kMaxSamples))
      ->capture_default_str();
  cmd->add_option("--state", args->state, "Start state x,y,vx,vy[,ax,ay] (m, m/s, m/s^2)")
      ->capture_default_str();
  cmd->add_option("--steps", args->steps,
                  "Horizon m of the region probability (the predictor's horizon is at most " +
                      std::to_string(kMaxHorizonSteps) + " steps)")
      ->check(integer_in(
          0, kMaxHorizonSteps,
          "the predictor's horizon is at most " + std::to_string(kMaxHorizonSteps) + " steps"))
      ->capture_default_str();
  cmd->add_option("--region", args->region, "Region box x_min,x_max,y_min,y_max (m)")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Random seed")->check(seed())->capture_default_str();
  cmd->add_option("--sweep-dx", args->sweep,
                  "Grid study over these cell sizes, e.g. 0.1,0.05,0.02");
  cmd->add_option("--plot", args->plot, "Plot of the grid study (PNG or SVG)");
  cmd->add_option("--csv", args->csv, "Write the grid study table as CSV");
  cmd->add_option("--max-states", args->max_states,
                  "Refuse a region probability whose DTMC exploration would store more states "
                  "than this, estimated before it runs")
      ->check(real_in(1, 1e15))
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print one JSON document (docs/json-output.md)");
  cmd->callback([args, &exit_code] { exit_code = run_validate(*args); });
}

}  // namespace hrisk::cli
