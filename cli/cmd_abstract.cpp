// hrisk abstract: the discrete abstraction's kernels from a motion model (docs/abstraction.md).
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "abstraction/abstraction_file.hpp"
#include "abstraction/from_motion_model.hpp"
#include "abstraction/grid.hpp"
#include "abstraction/kernel.hpp"
#include "abstraction/motion_model_file.hpp"
#include "abstraction/motion_model_fit.hpp"
#include "base/output_file.hpp"
#include "cli/cli_options.hpp"
#include "cli/commands.hpp"
#include "cli/progress_bar.hpp"

namespace hrisk::cli {

namespace {

struct AbstractArgs {
  std::string model;
  double dx = 0.05;
  double dt = 0.33;
  double max_speed = 2.5;
  double max_accel = 0;  // 0: the motion model's support (nothing truncated)
  double cut = 1e-12;
  std::string pdf = "selected";
  unsigned threads = 0;
  double memory_limit = 0;                       // bytes; 0: MemAvailable
  std::string dv_factor = "1", da_factor = "1";  // parsed here, for exact messages
  std::string out;
  bool json = false;
};

/// The build's report for --json (docs/json-output.md, "hrisk abstract").
nlohmann::ordered_json abstract_json(const AbstractArgs& a, const abstraction::Grid& grid,
                                     const abstraction::BuildEstimate& est,
                                     const abstraction::BuildStats& st) {
  nlohmann::ordered_json j;
  j["model"] = a.model;
  j["abstraction"] = a.out;
  j["pdf"] = a.pdf;
  j["grid"] = {{"dx_m", grid.dx()},
               {"dt_s", grid.dt()},
               {"dv_m_s", grid.dv()},
               {"da_m_s2", grid.da()},
               {"dv_factor", grid.dv_factor()},
               {"da_factor", grid.da_factor()},
               {"max_speed_m_s", grid.spec().max_speed},
               {"max_accel_m_s2", (grid.accel_radius() + 0.5) * grid.da()},
               {"velocity_cells", grid.num_velocities()},
               {"accel_cells", grid.num_accels()}};
  j["estimate"] = {
      {"kernels", est.kernels}, {"successors", est.successors}, {"peak_bytes", est.peak_bytes}};
  j["kernels"] = st.kernels;
  j["successors"] = st.successors;
  j["successors_per_kernel"] = st.kernels ? double(st.successors) / st.kernels : 0.0;
  j["bytes"] = st.bytes;
  j["truncation"] = {{"max", st.max_truncation},
                     {"speed", st.mass_speed},
                     {"accel", st.mass_accel},
                     {"cut", st.mass_cut},
                     {"cut_threshold", a.cut}};
  j["max_integration_error"] = st.max_integration_error;
  j["heading_error"] = st.heading_error;
  j["reflection_symmetric"] = st.reflection_symmetric;
  j["time_s"] = st.seconds;
  return j;
}

// A grid factor: an integer from 1 to kMaxGridFactor.
std::optional<int> parse_factor(const std::string& name, const std::string& text,
                                std::string& error) {
  int k = 0;
  const char* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, k);
  if (text.empty() || ec != std::errc() || p != end || k < 1 || k > abstraction::kMaxGridFactor) {
    error = fmt::format("{} must be an integer from 1 to {} (found '{}')", name,
                        abstraction::kMaxGridFactor, text);
    return std::nullopt;
  }
  return k;
}

/// The grid line printed before the kernels are built.
std::string grid_text(const AbstractArgs& a, const abstraction::AbstractionBuild& b) {
  const abstraction::Grid& grid = *b.grid;
  const int kv = grid.dv_factor(), ka = grid.da_factor();
  return fmt::format(
      "grid: dx = {} m, dt = {} s, dv = {:.4g} m/s{}, da = {:.4g} m/s^2{}; {} velocity cells (|v| "
      "<= {} m/s), {} acceleration cells (|a_x|, |a_y| <= {:.4g} m/s^2); estimate {} kernels, "
      "{}\n",
      a.dx, a.dt, grid.dv(), kv > 1 ? fmt::format(" ({} dx/dt)", kv) : "", grid.da(),
      ka > 1 ? fmt::format(" ({} dx/dt^2)", ka) : "", grid.num_velocities(), a.max_speed,
      grid.num_accels(), (grid.accel_radius() + 0.5) * grid.da(), b.estimate.kernels,
      bytes_text(static_cast<double>(b.estimate.peak_bytes)));
}

/// The build's report line.
std::string built_text(const abstraction::BuildStats& st) {
  return fmt::format(
      "built {} kernels, {} successors ({:.1f} per kernel), {} in {:.2f} s; truncation: up to "
      "{:.3g} of a kernel's probability is cut off (the worst kernel's; the worst per cause: "
      "beyond the speed bound {:.3g}, beyond the acceleration bound {:.3g}, successors at most "
      "the cut {:.3g}), mass a prediction counts as possibly bad (its upper bound); max "
      "integration error estimate {:.2g}; standing heading-average error {:.2g}; pdfs "
      "mirror-symmetric in a_perp: {}\n",
      st.kernels, st.successors, st.kernels ? double(st.successors) / st.kernels : 0.0,
      bytes_text(static_cast<double>(st.bytes)), st.seconds, st.max_truncation, st.mass_speed,
      st.mass_accel, st.mass_cut, st.max_integration_error, st.heading_error,
      st.reflection_symmetric ? "yes" : "no");
}

/// The memory check's refusal, in the command line's words (--dx, --memory-limit).
std::string memory_error_text(const AbstractArgs& a, const abstraction::AbstractionBuild& b) {
  return fmt::format(
      "error: the abstraction at dx = {} m, dt = {} s needs about {} ({} kernels, about {} "
      "successors) but {} {}; use a coarser --dx or a lower --max-speed\n",
      a.dx, a.dt, bytes_text(static_cast<double>(b.estimate.peak_bytes)), b.estimate.kernels,
      b.estimate.successors, bytes_text(b.memory_limit),
      a.memory_limit > 0 ? "are allowed (--memory-limit)" : "are available");
}

int run_abstract(const AbstractArgs& a) {
  if (auto e = base::output_is_input(a.out, {a.model})) {
    std::cerr << *e << "\n";
    return 1;
  }
  const abstraction::MotionModelLoad loaded = abstraction::load_motion_model(a.model);
  if (!loaded.model) {
    std::cerr << loaded.error << "\n";
    return 1;
  }
  std::string err;
  const auto kv = parse_factor("--dv-factor", a.dv_factor, err);
  const auto ka = kv ? parse_factor("--da-factor", a.da_factor, err) : std::nullopt;
  if (!kv || !ka) {
    std::cerr << "error: " << err << "\n";
    return 1;
  }
  abstraction::AbstractionRequest request;
  request.dx = a.dx;
  request.dt = a.dt;
  request.max_speed = a.max_speed;
  request.max_accel = a.max_accel;
  request.dv_factor = *kv;
  request.da_factor = *ka;
  request.cut = a.cut;
  request.pdf = a.pdf == "gaussian"  ? abstraction::PdfChoice::gaussian
                : a.pdf == "kernels" ? abstraction::PdfChoice::kernels
                                     : abstraction::PdfChoice::selected;
  request.threads = a.threads;
  request.memory_limit = a.memory_limit;
  ProgressBar progress;
  request.progress = progress.callback();
  auto print_warnings = [](const abstraction::AbstractionBuild& b) {
    for (const auto& w : b.warnings) std::cerr << "warning: " << w << "\n";
  };
  request.before_build = [&](const abstraction::AbstractionBuild& b) {
    print_warnings(b);
    std::cerr << grid_text(a, b);
  };
  const abstraction::AbstractionBuild built =
      abstraction::build_abstraction(*loaded.model, a.model, request);
  progress.finish();
  if (!built.abstraction) {
    if (built.over_memory_limit) print_warnings(built);
    std::cerr << (built.over_memory_limit ? memory_error_text(a, built)
                                          : "error: " + built.error + "\n");
    return 1;
  }
  std::cerr << built_text(built.stats);
  if (auto e = abstraction::save_abstraction(*built.abstraction, a.out)) {
    std::cerr << *e << "\n";
    return 1;
  }
  std::cerr << "wrote " << a.out << "\n";
  if (a.json)
    std::cout << abstract_json(a, *built.grid, built.estimate, built.stats).dump(2) << "\n";
  return 0;
}

}  // namespace

void register_abstract(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<AbstractArgs>();
  CLI::App* cmd = app.add_subcommand(
      "abstract", "Build the discrete abstraction's transition kernels from a motion model");
  cmd->add_option("model", args->model, "motion-model.json written by 'hrisk fit'")->required();
  // --dx and --dt: finite and > 0, checked by Grid::make (with the grid's size: a grid too fine
  // is refused there, one too coarse is a single cell), before the memory estimate.
  cmd->add_option("--dx", args->dx, "Position cell size, m")->capture_default_str();
  cmd->add_option("--dt", args->dt, "Time step, s")->capture_default_str();
  cmd->add_option("--max-speed", args->max_speed, "Speed bound of the velocity grid, m/s")
      ->check(real_in(0, 100))
      ->capture_default_str();
  cmd->add_option("--max-accel", args->max_accel,
                  "Acceleration bound, m/s^2 (default 0: the model's support, nothing truncated)")
      ->check(zero_or_real_in(1e-3, 1e3));
  cmd->add_option("--cut", args->cut, "Successors with probability <= CUT go to epsilon")
      ->check(real_in(0, 1, Ends::open_high))
      ->capture_default_str();
  cmd->add_option("--pdf", args->pdf, "Which fitted pdfs to use")
      ->check(CLI::IsMember({"selected", "gaussian", "kernels"}))
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "Worker threads (0: all cores)")
      ->check(integer_in(0, kMaxThreads))
      ->capture_default_str();
  cmd->add_option("--memory-limit", args->memory_limit,
                  "Refuse builds needing more bytes than this (default 0: available memory)")
      ->check(real_in(0, 1e18));
  cmd->add_option("--dv-factor", args->dv_factor,
                  "Velocity cells K dx/dt wide (integer >= 1; 1: the paper's aligned grid)")
      ->capture_default_str();
  cmd->add_option("--da-factor", args->da_factor,
                  "Acceleration cells K dx/dt^2 wide (integer >= 1; 1: the paper's aligned grid)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Output abstraction file (.hra)")->required();
  cmd->add_flag("--json", args->json, "also print the build's report as one JSON document");
  cmd->callback([args, &exit_code] { exit_code = run_abstract(*args); });
}

}  // namespace hrisk::cli
