// hrisk simulate-trajectories: synthetic trajectories from a fitted motion model (eqs. 3-4).
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "abstraction/motion_model_file.hpp"
#include "abstraction/motion_model_fit.hpp"
#include "abstraction/write_trajectories.hpp"
#include "base/output_file.hpp"
#include "cli/cli_options.hpp"
#include "cli/commands.hpp"
#include "models/human_motion.hpp"

namespace hrisk::cli {

namespace {

// The states are held in memory, then written as CSV (about 100 bytes per sample in all).
constexpr std::size_t kMaxTracks = 1'000'000, kMaxSteps = 1'000'000;
constexpr double kMaxSamples = 1e7;

struct SimulateArgs {
  std::string model;
  std::size_t tracks = 20;
  std::size_t steps = 50;
  std::uint64_t seed = 1;
  double speed = 1.0;
  double area = 10.0;
  std::string pdf = "selected";
  std::string out;
};

int run_simulate(const SimulateArgs& a) {
  if (!a.out.empty() && a.out != "-")
    if (auto e = base::output_is_input(a.out, {a.model})) {
      std::cerr << *e << "\n";
      return 1;
    }
  const abstraction::MotionModelLoad loaded = abstraction::load_motion_model(a.model);
  if (!loaded.model) {
    std::cerr << loaded.error << "\n";
    return 1;
  }
  const double samples = static_cast<double>(a.tracks) * (static_cast<double>(a.steps) + 1);
  if (samples > kMaxSamples) {
    std::cerr << fmt::format(
        "error: {} tracks of {} steps are {:.3g} samples, held in memory (about {}); at most {:g} "
        "(fewer --tracks or --steps; run it several times with different --seed for more)\n",
        a.tracks, a.steps, samples, bytes_text(100 * samples), kMaxSamples);
    return 1;
  }
  const abstraction::PdfChoice choice = a.pdf == "gaussian"  ? abstraction::PdfChoice::gaussian
                                        : a.pdf == "kernels" ? abstraction::PdfChoice::kernels
                                                             : abstraction::PdfChoice::selected;
  const models::HumanMotionModel model(abstraction::to_parameters(loaded.model->fit, choice));
  // One generator for the start states and all steps: the output depends on the seed only.
  std::mt19937_64 rng(a.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::vector<models::HumanState>> tracks;
  for (std::size_t i = 0; i < a.tracks; ++i) {
    models::HumanState s;
    s.p = {a.area * unit(rng), a.area * unit(rng)};
    s.heading = 2 * std::numbers::pi * unit(rng);
    s.v = a.speed * Eigen::Vector2d(std::cos(s.heading), std::sin(s.heading));
    tracks.push_back(model.simulate(s, a.steps, rng));
  }
  const std::string csv = abstraction::trajectories_csv(tracks, model.dt());
  if (a.out.empty() || a.out == "-") {
    std::cout << csv;
    return 0;
  }
  if (auto e = base::write_file(a.out, csv)) {
    std::cerr << *e << "\n";
    return 1;
  }
  std::cerr << fmt::format("wrote {} tracks of {} steps (dt = {} s) to {}\n", a.tracks, a.steps,
                           model.dt(), a.out);
  return 0;
}

}  // namespace

void register_simulate_trajectories(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate-trajectories", "Synthetic trajectories (CSV t,id,x,y) from a motion model, seeded");
  cmd->add_option("--model", args->model, "motion-model.json written by 'hrisk fit'")->required();
  cmd->add_option("--tracks", args->tracks, "Number of trajectories")
      ->check(integer_in(1, kMaxTracks))
      ->capture_default_str();
  cmd->add_option("--steps", args->steps, "Steps per trajectory")
      ->check(integer_in(1, kMaxSteps))
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Random seed")->check(seed())->capture_default_str();
  cmd->add_option("--speed", args->speed, "Initial speed, m/s (random heading)")
      ->check(real_in(0, 100))
      ->capture_default_str();
  cmd->add_option("--area", args->area, "Start positions uniform in [0, AREA]^2, m")
      ->check(real_in(0, 1e6))
      ->capture_default_str();
  cmd->add_option("--pdf", args->pdf, "Which fitted pdfs to sample")
      ->check(CLI::IsMember({"selected", "gaussian", "kernels"}))
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Output CSV file (default: standard output)");
  cmd->callback([args, &exit_code] { exit_code = run_simulate(*args); });
}

}  // namespace hrisk::cli
