// hrisk predict: one collision prediction from a measured human state, by the fast path, and
// optionally by the general path (properties checked on the exported local DTMC).
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <new>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "abstraction/local_dtmc.hpp"
#include "api/hrisk.hpp"
#include "base/output_file.hpp"
#include "cli/cell_setup.hpp"
#include "cli/cli_options.hpp"
#include "cli/commands.hpp"
#include "cli/model_input.hpp"
#include "cli/predict_plot.hpp"
#include "workcell/calibration.hpp"
#include "workcell/robot_environment.hpp"

namespace hrisk::cli {

namespace {

struct PredictCommand {
  std::string scenario, abstraction, state, props;
  std::string calibration;  // --calibration FILE
  double time = 0;
  double tracker_sigma = 0;  // m
  std::uint64_t seed = 1;
  bool json = false;
  bool no_early_exit = false;
  std::string plot;  // --plot FILE
};

/// x,y,vx,vy[,ax,ay]
std::optional<std::vector<double>> parse_state(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double x = 0;
    auto [p, ec] = std::from_chars(item.data(), item.data() + item.size(), x);
    if (ec != std::errc() || p != item.data() + item.size() || !std::isfinite(x))
      return std::nullopt;
    v.push_back(x);
  }
  if (v.size() != 4 && v.size() != 6) return std::nullopt;
  if (v.size() == 4) v.insert(v.end(), {0.0, 0.0});
  return v;
}

// The general path: the properties of o.props on the local DTMC from `start`, with the robot
// as the environment, added to `j` ("properties", "local_dtmc_states"); false (printed) on error.
bool general_path(const PredictCommand& o, const CellSetup& cell, const models::CellState& start,
                  const workcell::PredictorOptions& options, const workcell::Prediction& p,
                  nlohmann::ordered_json& j) {
  const auto& sc = cell.scenario;
  if (p.status != workcell::PredictionStatus::ok) {
    std::cerr << "hrisk predict: error: the general path cannot start from this state either: "
              << p.decided_by << "\n";
    return false;
  }
  std::ifstream in(o.props);
  if (!in) {
    std::cerr << o.props << ": error: cannot open the property file\n";
    return false;
  }
  std::stringstream text;
  text << in.rdbuf();
  std::string error;
  auto local = abstraction::build_local_dtmc(
      cell.abstraction, {start.px, start.py, start.vx, start.vy, start.ax, start.ay}, options.steps,
      std::nullopt, error);
  if (!local) {
    std::cerr << "hrisk predict: error: " << error << "\n";
    return false;
  }
  auto env = workcell::make_robot_environment(sc, cell.plan, o.time, local->dtmc, error,
                                              cell.transitions->dv());
  if (!env) {
    std::cerr << "hrisk predict: error: " << error << "\n";
    return false;
  }
  // The general path is the façade's: parse against the local DTMC and the robot's atoms.
  auto props = hrisk::parse_properties(text.str(), local->dtmc, &*env, {}, o.props);
  if (!props) {
    for (const auto& e : props.errors) std::cerr << e;
    return false;
  }
  auto& list = j["properties"] = nlohmann::ordered_json::array();
  for (const auto& prop : props.properties) {
    // The local DTMC holds `options.steps` steps: a longer bound is an error, not a number.
    hrisk::CheckOptions check_options;
    check_options.horizon = options.steps;
    auto r = hrisk::check(local->dtmc, prop, &*env, check_options);
    nlohmann::ordered_json pj{{"property", prop.text}};
    if (!r.error.empty())
      pj["error"] = r.error;
    else if (r.boolean)
      pj["value"] = r.value != 0;
    else
      pj["value"] = r.value;
    pj["method"] = r.method;
    list.push_back(pj);
  }
  j["local_dtmc_states"] = local->dtmc.num_states();
  return true;
}

// The text report of a prediction (and of the general path's properties in `j`).
void print_prediction(const PredictCommand& o, const CellSetup& cell, const std::vector<double>& s,
                      const models::CellState& start, const workcell::PredictorOptions& options,
                      const workcell::Prediction& p, double us, const nlohmann::ordered_json& j) {
  const auto& sc = cell.scenario;
  std::cout << fmt::format(
      "Human at ({}, {}) m moving ({}, {}) m/s: cell P=({}, {}) V=({}, {}) A=({}, {})\n", s[0],
      s[1], s[2], s[3], start.px, start.py, start.vx, start.vy, start.ax, start.ay);
  if (o.tracker_sigma > 0)
    std::cout << fmt::format(
        "  a tracker's estimate with {} m of noise: the prediction starts from {} cells\n",
        o.tracker_sigma, j["start_cells"].get<std::size_t>());
  std::cout << fmt::format("Robot at t = {} s: {} ({})\n", o.time, cell.plan.phase_name(o.time),
                           cell.plan.fast_at(o.time) ? "fast" : "slow");
  if (sc.question == workcell::Question::go_commitment)
    std::cout << fmt::format(
        "Judged: a GO runs the plan for {:.2f} s (dt + latency), then brakes for {} s; impact = "
        "{}\n",
        sc.go_time(), sc.stop_time,
        sc.impact_rule == workcell::ImpactRule::robot_speed
            ? fmt::format("contact with a link point faster than {} m/s", sc.robot_speed_threshold)
            : fmt::format("relative speed above {} m/s", sc.relative_speed_threshold));
  std::cout << fmt::format("P(impact within {} steps = {:.2f} s) in [{}, {}]\n", options.steps,
                           options.steps * sc.dt, format_number(p.bad), format_number(p.upper()));
  std::cout << fmt::format("  bad {}, truncation {}, undecided {}, safe {}\n", format_number(p.bad),
                           format_number(p.truncation), format_number(p.undecided),
                           format_number(p.safe));
  if (j.contains("calibrated_upper"))
    std::cout << fmt::format(
        "Calibrated (--calibration): P(impact) <= {} (the model's {}, raised to its bin's bound; "
        "docs/prediction.md)\n",
        format_number(j["calibrated_upper"].get<double>()), format_number(p.upper()));
  if (p.status != workcell::PredictionStatus::ok)
    std::cout << fmt::format("Verdict: HALT (cannot predict: {}: {})\n",
                             workcell::to_string(p.status), p.decided_by);
  else
    std::cout << fmt::format(
        "Verdict: {} (threshold {}: {}; {} of {} steps, {} states, {:.1f} us)\n",
        j["verdict"].get<std::string>(), sc.halt_threshold, p.decided_by, p.steps_run,
        options.steps, p.states_touched, us);
  if (j.contains("properties")) {
    std::cout << fmt::format("\nGeneral path on the local DTMC ({} states):\n",
                             j["local_dtmc_states"].get<std::size_t>());
    for (const auto& pj : j["properties"])
      std::cout << "  " << pj["property"].get<std::string>() << " = "
                << (pj.contains("error") ? "error: " + pj["error"].get<std::string>()
                                         : pj["value"].dump())
                << "\n";
  }
}

// A prediction for one state: the fast path, then (with --props) the general path, then the
// report.
int run_predict(const PredictCommand& o) {
  auto state = parse_state(o.state);
  if (!state) {
    std::cerr << "hrisk predict: error: --state expects x,y,vx,vy or x,y,vx,vy,ax,ay (numbers in "
                 "m, m/s, m/s^2), got '"
              << o.state << "'\n";
    return 1;
  }
  if (o.tracker_sigma > 0 && !o.props.empty()) {
    std::cerr << "hrisk predict: error: --props checks the local DTMC from the state's one "
                 "cell; with --tracker-sigma the prediction starts from several (give one)\n";
    return 1;
  }
  auto cell = load_cell(o.scenario, o.abstraction, o.seed, o.time + 60);
  if (!cell) return 1;
  const auto& sc = cell->scenario;
  const auto& s = *state;
  if (!sc.workspace.contains(s[0], s[1])) {
    std::cerr << fmt::format(
        "hrisk predict: error: the human at ({}, {}) is outside the workspace "
        "[{}, {}] x [{}, {}] of {}\n",
        s[0], s[1], sc.workspace.x_min, sc.workspace.x_max, sc.workspace.y_min, sc.workspace.y_max,
        o.scenario);
    return 1;
  }
  const auto start =
      workcell::cell_state_of(*cell->transitions, s[0], s[1], s[2], s[3], s[4], s[5]);
  auto options = cell->predictor_options();
  options.early_exit = !o.no_early_exit;
  std::optional<workcell::Calibration> calibration;
  if (!o.calibration.empty()) {
    auto loaded = workcell::load_calibration_for(o.calibration, cell->abstraction, o.abstraction);
    if (!loaded.calibration) {
      std::cerr << loaded.error << "\n";
      return 1;
    }
    if (auto e = workcell::tracker_mismatch(*loaded.calibration, o.calibration, o.tracker_sigma)) {
      std::cerr << *e << "\n";
      return 1;
    }
    calibration = std::move(loaded.calibration);
    // The predictor decides at the model bound that stands for θ (u < t ⇔ bound(u) < θ).
    const double t = calibration->model_threshold(sc.halt_threshold);
    if (t > 0) options.halt_threshold = t;
  }
  workcell::CollisionPredictor predictor(*cell->transitions, cell->robot, cell->plan, options);
  const auto t_start = std::chrono::steady_clock::now();
  const workcell::HumanState human{s[0], s[1], s[2], s[3], s[4], s[5]};
  const workcell::RobotState robot_now{o.time, 1, false};
  // With a tracker's noise: from the cells the estimate's error allows (DecisionOptions).
  const auto spread = workcell::noisy_start(*cell->transitions, human, o.tracker_sigma, sc.dt);
  const auto p = o.tracker_sigma > 0 ? predictor.predict(spread, robot_now)
                                     : predictor.predict(human, robot_now);
  const double us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t_start).count();

  nlohmann::ordered_json j;
  j["time"] = o.time;
  j["phase"] = cell->plan.phase_name(o.time);
  j["robot_fast"] = cell->plan.fast_at(o.time);
  j["cell"] = {start.px, start.py, start.vx, start.vy, start.ax, start.ay};
  j["tracker_sigma"] = o.tracker_sigma;
  j["start_cells"] = spread.size();
  j["steps"] = options.steps;
  j["question"] = sc.question == workcell::Question::plan ? "plan" : "go_commitment";
  j["go_time"] = sc.question == workcell::Question::plan ? nlohmann::ordered_json(nullptr)
                                                         : nlohmann::ordered_json(sc.go_time());
  j["impact_rule"] =
      sc.impact_rule == workcell::ImpactRule::robot_speed ? "robot_speed" : "relative_speed";
  j["probability"] = {p.bad, p.upper()};
  j["bad"] = p.bad;
  j["truncation"] = p.truncation;
  j["undecided"] = p.undecided;
  j["safe"] = p.safe;
  bool halt = p.halt || p.status != workcell::PredictionStatus::ok;
  if (calibration) {
    const double bound = calibration->bound(std::max(p.upper(), 1.0 - p.safe));
    j["model_upper"] = p.upper();
    j["calibrated_upper"] = bound;
    halt = halt || bound >= sc.halt_threshold;
  }
  j["verdict"] = halt ? "HALT" : "GO";
  j["status"] = workcell::to_string(p.status);
  j["decided_by"] = p.decided_by;
  j["steps_run"] = p.steps_run;
  j["stopped_early"] = p.stopped_early;
  j["states_touched"] = p.states_touched;
  j["latency_us"] = us;

  if (!o.props.empty()) {
    try {
      if (!general_path(o, *cell, start, options, p, j)) return 1;
    } catch (const std::bad_alloc&) {
      // The local DTMC of all m steps is held in memory (23 M states at 5 cm): the verdict of
      // the fast path still stands and is printed, the error says what did not fit.
      j.erase("properties");
      if (!o.json) print_prediction(o, *cell, s, start, options, p, us, j);
      std::cerr << "hrisk predict: error: out of memory building or checking the local DTMC of "
                   "--props (all m steps are held in memory; a coarser abstraction needs less): "
                   "the general path's properties are not checked\n";
      return 1;
    }
  }
  if (o.json)
    std::cout << j.dump(2) << "\n";
  else
    print_prediction(o, *cell, s, start, options, p, us, j);
  // --plot: the picture of this decision (cli/predict_plot.hpp), after the report.
  if (!o.plot.empty()) {
    auto e = base::output_is_input(o.plot, {o.scenario, o.abstraction, o.calibration, o.props});
    if (!e) e = plot_prediction(*cell, predictor, human, spread, robot_now, j, o.plot);
    if (e) {
      std::cerr << *e << "\n";
      return 1;
    }
    if (!o.json) std::cout << "wrote " << o.plot << "\n";
  }
  return 0;
}

}  // namespace

void register_predict(CLI::App& app, int& exit_code) {
  auto* cmd =
      app.add_subcommand("predict", "One collision prediction (HALT/GO) from a human state");
  auto o = std::make_shared<PredictCommand>();
  cmd->add_option("--scenario", o->scenario, "scenario file (.yaml)")->required();
  cmd->add_option("--abstraction", o->abstraction, "abstraction file (.hra, hrisk abstract)")
      ->required();
  cmd->add_option("--state", o->state, "x,y,vx,vy[,ax,ay] in m, m/s, m/s^2")->required();
  cmd->add_option("--time", o->time,
                  "plan time of the robot, s (default 0; the plan is realised up to it)")
      ->check(real_in(0, kMaxPlanTime, Ends::closed,
                      "the plan is realised up to this time, in memory"));
  cmd->add_option("--calibration", o->calibration,
                  "a calibration table of the abstraction (hrisk simulate --write-calibration): "
                  "the verdict on the calibrated bound (docs/prediction.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--seed", o->seed, "seed of the plan's random dwell times (default 1)")
      ->check(seed());
  cmd->add_option("--tracker-sigma", o->tracker_sigma,
                  "m: the state is a tracker's estimate with this Gaussian position noise per "
                  "sample and axis; predict from the cells its error allows (default 0: the "
                  "point)")
      ->check(real_in(0, 1));
  cmd->add_option("--props", o->props,
                  "also check these properties on the local DTMC (general path; time-varying "
                  "atoms: occupied = the inflated robot covers the cell, moving = ... a part of "
                  "it faster than thresholds.robot_speed, relspeed m/s, dist m; "
                  "docs/property-language.md section 6)");
  cmd->add_flag("--no-early-exit", o->no_early_exit, "propagate all m steps");
  cmd->add_flag("--json", o->json, "print one JSON document");
  cmd->add_option("--plot", o->plot,
                  "also draw the decision into FILE (.png, .svg, .pdf): the arm now and the "
                  "cells it sweeps, the person, the probability mass per cell at each step and "
                  "the verdict (scripts/plot_predict.py, matplotlib)");
  cmd->callback([o, &exit_code] { exit_code = run_predict(*o); });
}

}  // namespace hrisk::cli
