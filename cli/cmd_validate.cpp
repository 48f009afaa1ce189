// hrisk validate: the abstraction against Monte Carlo simulation of the continuous model.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "abstraction/abstraction_file.hpp"
#include "abstraction/motion_model_file.hpp"
#include "abstraction/motion_model_fit.hpp"
#include "abstraction/validate.hpp"
#include "cli/commands.hpp"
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
};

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

int run_validate(const ValidateArgs& a) {
  const auto t_load = std::chrono::steady_clock::now();
  const abstraction::AbstractionLoad abs_load = abstraction::load_abstraction(a.abstraction);
  if (!abs_load.abstraction) {
    std::cerr << abs_load.error << "\n";
    return 1;
  }
  std::cout << fmt::format(
      "loaded {} ({} kernels, {} successors) in {:.2f} ms\n", a.abstraction,
      abs_load.abstraction->num_kernels(), abs_load.abstraction->num_successors(),
      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t_load).count());
  const abstraction::Abstraction& abs = *abs_load.abstraction;
  const abstraction::Grid& g = abs.grid();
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
  const models::HumanMotionModel model(params);

  std::vector<double> st, rg;
  if (!parse_list(a.state, st) || (st.size() != 4 && st.size() != 6)) {
    std::cerr << "error: --state must be x,y,vx,vy or x,y,vx,vy,ax,ay (m, m/s, m/s^2)\n";
    return 1;
  }
  if (!parse_list(a.region, rg) || rg.size() != 4 || !(rg[0] < rg[1]) || !(rg[2] < rg[3])) {
    std::cerr << "error: --region must be x_min,x_max,y_min,y_max with min < max (m)\n";
    return 1;
  }
  if (a.samples == 0) {
    std::cerr << "error: --samples must be > 0\n";
    return 1;
  }
  const abstraction::Box region{rg[0], rg[1], rg[2], rg[3]};
  models::HumanState start;
  start.p = {st[0], st[1]};
  start.v = {st[2], st[3]};
  if (st.size() == 6) start.a = {st[4], st[5]};
  start.heading = std::atan2(start.v.y(), start.v.x());
  const abstraction::CellState cell{g.position_cell(st[0]),       g.position_cell(st[1]),
                                    g.velocity_cell(start.v.x()), g.velocity_cell(start.v.y()),
                                    g.accel_cell(start.a.x()),    g.accel_cell(start.a.y())};
  if (!g.has_velocity(cell.vx, cell.vy) || !g.has_accel(cell.ax, cell.ay) ||
      !abs.has_kernel(cell.vx, cell.vy, cell.ax, cell.ay)) {
    std::cerr << fmt::format(
        "error: the state's cell (v cell ({}, {}), a cell ({}, {})) is outside the abstraction's "
        "grid (|v| <= {} m/s, |a_x|, |a_y| <= {:.4g} m/s^2)\n",
        cell.vx, cell.vy, cell.ax, cell.ay, g.spec().max_speed, (g.accel_radius() + 0.5) * g.da());
    return 1;
  }

  // 1. One step from the cell centre.
  const auto one = abstraction::compare_one_step(abs, model, cell, a.samples, a.seed);
  std::cout << fmt::format(
      "one step from cell P=({}, {}) V=({}, {}) A=({}, {}) [centre x={:.4g} y={:.4g} vx={:.4g} "
      "vy={:.4g} ax={:.4g} ay={:.4g}], dx = {} m, dt = {} s{}, {} samples, 99% Wilson "
      "intervals\n",
      cell.px, cell.py, cell.vx, cell.vy, cell.ax, cell.ay, g.position_centre(cell.px),
      g.position_centre(cell.py), g.velocity_centre(cell.vx), g.velocity_centre(cell.vy),
      g.accel_centre(cell.ax), g.accel_centre(cell.ay), g.dx(), g.dt(),
      g.aligned() ? ""
                  : fmt::format(", dv = {} dx/dt, da = {} dx/dt^2", g.dv_factor(), g.da_factor()),
      a.samples);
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

  // 2. m steps: P(F<=m region) from the cell centre.
  const auto dtmc = abstraction::region_probability(abs, cell, a.steps, region);
  const models::HumanState centre = abstraction::cell_centre_state(g, cell, start.heading);
  const auto mc =
      abstraction::region_probability_mc(model, centre, a.steps, region, a.samples, a.seed + 1);
  std::cout << fmt::format(
      "\nP(F<={} region [{}, {}) x [{}, {})) from the cell centre:\n  DTMC [{:.6g}, {:.6g}] "
      "({} states, {:.3g} s{})\n  MC    {:.6g} in [{:.6g}, {:.6g}] (99%, {} samples, {:.3g} s)\n"
      "  |DTMC - MC| = {:.3g}; MC time / DTMC time = {:.3g}\n",
      a.steps, region.x_min, region.x_max, region.y_min, region.y_max, dtmc.probability,
      dtmc.probability + dtmc.truncation, dtmc.states, dtmc.seconds,
      dtmc.unexpanded > 0 ? fmt::format(", {:.3g} unexpanded", dtmc.unexpanded) : "",
      mc.probability, mc.interval.low, mc.interval.high, a.samples, mc.seconds,
      std::abs(dtmc.probability - mc.probability), mc.seconds / std::max(dtmc.seconds, 1e-9));

  // 3. The grid study.
  if (!a.sweep.empty()) {
    std::vector<double> dxs;
    if (!parse_list(a.sweep, dxs)) {
      std::cerr << "error: --sweep-dx must be a comma list of cell sizes (m)\n";
      return 1;
    }
    for (double d : dxs)
      if (!(d > 0)) {
        std::cerr << fmt::format("error: --sweep-dx: every dx must be > 0 (found {})\n", d);
        return 1;
      }
    const auto mc0 =
        abstraction::region_probability_mc(model, start, a.steps, region, a.samples, a.seed + 2);
    abstraction::KernelOptions ko;
    ko.cut = abs.cut();
    ko.progress = true;
    const auto rows = abstraction::grid_study(params, g.dt(), g.spec().max_speed, dxs, start,
                                              a.steps, region, ko, g.dv_factor(), g.da_factor());
    std::cout << fmt::format(
        "\ngrid study: P(F<={} region) from x={} y={} vx={} vy={}; MC from the exact state: "
        "{:.6g} in [{:.6g}, {:.6g}] ({} samples, {:.3g} s)\n",
        a.steps, st[0], st[1], st[2], st[3], mc0.probability, mc0.interval.low, mc0.interval.high,
        a.samples, mc0.seconds);
    std::cout << fmt::format("{:>8} {:>12} {:>12} {:>10} {:>9} {:>9} {:>9} {:>8}\n", "dx", "DTMC",
                             "DTMC+eps", "|D-MC|", "kernels", "build s", "DTMC s", "states");
    std::ostringstream csv;
    csv << "dx,dtmc,dtmc_upper,mc,mc_low,mc_high,kernels,build_seconds,dtmc_seconds,mc_seconds,"
           "states\n";
    for (const auto& r : rows) {
      std::cout << fmt::format(
          "{:>8} {:>12.6g} {:>12.6g} {:>10.3g} {:>9} {:>9.3g} {:>9.3g} {:>8}\n", r.dx,
          r.dtmc.probability, r.dtmc.probability + r.dtmc.truncation,
          std::abs(r.dtmc.probability - mc0.probability), r.kernels, r.build_seconds,
          r.dtmc.seconds, r.dtmc.states);
      csv << fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{},{},{},{}\n", r.dx,
                         r.dtmc.probability, r.dtmc.probability + r.dtmc.truncation,
                         mc0.probability, mc0.interval.low, mc0.interval.high, r.kernels,
                         r.build_seconds, r.dtmc.seconds, mc0.seconds, r.dtmc.states);
    }
    std::string csv_path = a.csv;
    if (csv_path.empty() && !a.plot.empty())
      csv_path =
          (fs::temp_directory_path() / fmt::format("hrisk_grid_study_{}.csv", getpid())).string();
    if (!csv_path.empty()) {
      std::ofstream os(csv_path);
      if (!os || !(os << csv.str())) {
        std::cerr << csv_path << ": error: cannot write the file\n";
        return 1;
      }
    }
    if (!a.plot.empty()) {
      const std::string script = find_script("plot_grid_study.py");
      if (script.empty()) {
        std::cerr << "error: scripts/plot_grid_study.py not found (set HRISK_SCRIPTS_DIR)\n";
        return 1;
      }
      const int rc = run_program({python_interpreter(), script, csv_path, a.plot});
      if (a.csv.empty()) fs::remove(csv_path);
      if (rc != 0) {
        std::cerr << fmt::format(
            "error: the plot script failed (exit {}); it needs Python 3 with matplotlib\n", rc);
        return 1;
      }
      std::cout << "wrote " << a.plot << "\n";
    }
  } else if (!a.plot.empty()) {
    std::cerr << "error: --plot needs --sweep-dx\n";
    return 1;
  }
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
  cmd->add_option("--samples", args->samples, "Monte Carlo samples")->capture_default_str();
  cmd->add_option("--state", args->state, "Start state x,y,vx,vy[,ax,ay] (m, m/s, m/s^2)")
      ->capture_default_str();
  cmd->add_option("--steps", args->steps, "Horizon m of the region probability")
      ->capture_default_str();
  cmd->add_option("--region", args->region, "Region box x_min,x_max,y_min,y_max (m)")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Random seed")->capture_default_str();
  cmd->add_option("--sweep-dx", args->sweep,
                  "Grid study over these cell sizes, e.g. 0.1,0.05,0.02");
  cmd->add_option("--plot", args->plot, "Plot of the grid study (PNG or SVG)");
  cmd->add_option("--csv", args->csv, "Write the grid study table as CSV");
  cmd->callback([args, &exit_code] { exit_code = run_validate(*args); });
}

}  // namespace hrisk::cli
