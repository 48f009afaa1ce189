// Loading a robot cell and deciding for the people in it (api/cell.hpp).
#include "api/cell.hpp"

#include <cmath>
#include <exception>
#include <optional>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "abstraction/abstraction_file.hpp"
#include "abstraction/from_motion_model.hpp"
#include "abstraction/motion_model_file.hpp"
#include "workcell/calibration.hpp"

namespace hrisk {

Cell::Cell(workcell::Scenario s, abstraction::Abstraction a, workcell::Plan p)
    : scenario(std::move(s)),
      abstraction(std::move(a)),
      robot(scenario.planar_robot()),
      plan(std::move(p)) {
  transitions = std::make_unique<abstraction::KernelTransitions>(
      abstraction, static_cast<int>(scenario.steps()));
  predictor = std::make_unique<workcell::CollisionPredictor>(*transitions, robot, plan,
                                                             predictor_options());
  rule = std::make_unique<workcell::DecisionRule>(*transitions, *predictor, scenario, plan);
}

workcell::PredictorOptions Cell::predictor_options() const {
  return workcell::predictor_options(scenario);
}

Decision Cell::decide(const std::vector<workcell::HumanState>& people,
                      double plan_time) const noexcept {
  try {
    std::vector<PersonSeen> seen(people.size());
    for (std::size_t i = 0; i < people.size(); ++i) {
      seen[i].id = std::to_string(i);
      seen[i].state = people[i];
    }
    return decide(seen, RobotInput{RobotMode::running, plan_time, 1, std::nullopt});
  } catch (const std::exception& e) {  // memory for the list: fail safe
    return workcell::DecisionRule::halt_for(Reason::internal_error,
                                            fmt::format("cannot decide: {}", e.what()));
  }
}

namespace {

std::optional<abstraction::Abstraction> abstraction_for(const workcell::Scenario& s,
                                                        const std::filesystem::path& scenario_path,
                                                        const std::filesystem::path& path,
                                                        const CellOptions& options,
                                                        LoadedCell& out) {
  if (path.extension() == ".json") {
    const auto model = abstraction::load_motion_model(path.string());
    if (!model.model) {
      out.errors.push_back(model.error);
      out.diagnostics.push_back(model.diagnostic);
      return std::nullopt;
    }
    abstraction::AbstractionRequest request;
    request.dx = s.dx;
    request.dt = s.dt;
    request.memory_limit = options.memory_limit;
    request.threads = options.threads;
    auto built = abstraction::build_abstraction(*model.model, path.string(), request);
    for (auto& w : built.warnings) {
      out.diagnostics.push_back(
          {.severity = Severity::warning, .message = w, .file = path.string()});
      out.warnings.push_back(headline(out.diagnostics.back()));
    }
    if (!built.abstraction) {
      out.diagnostics.push_back({.message = built.error, .file = path.string()});
      out.errors.push_back(headline(out.diagnostics.back()));
      return std::nullopt;
    }
    return std::move(built.abstraction);
  }
  auto loaded = abstraction::load_abstraction(path.string());
  if (!loaded.abstraction) {
    out.errors.push_back(loaded.error);
    out.diagnostics.push_back(loaded.diagnostic);
    return std::nullopt;
  }
  const auto& grid = loaded.abstraction->grid();
  auto differs = [](double a, double b) {
    return std::abs(a - b) > 1e-9 * std::max(1.0, std::abs(b));
  };
  if (differs(grid.dx(), s.dx) || differs(grid.dt(), s.dt)) {
    out.diagnostics.push_back(
        {.message =
             fmt::format("the abstraction was built for dx = {} m, dt = {} s, but the "
                         "scenario {} asks for dx = {} m, dt = {} s (rebuild it with "
                         "hrisk abstract --dx {} --dt {})",
                         grid.dx(), grid.dt(), scenario_path.string(), s.dx, s.dt, s.dx, s.dt),
         .file = path.string()});
    out.errors.push_back(headline(out.diagnostics.back()));
    return std::nullopt;
  }
  return std::move(loaded.abstraction);
}

}  // namespace

LoadedCell load_cell(const std::filesystem::path& scenario_path,
                     const std::filesystem::path& abstraction_path, const CellOptions& options) {
  LoadedCell out;
  try {
    auto loaded = workcell::load_scenario(scenario_path);
    for (const auto& issue : loaded.issues) out.errors.push_back(format(issue));
    out.diagnostics = std::move(loaded.issues);
    if (!loaded.scenario) return out;
    auto abs = abstraction_for(*loaded.scenario, scenario_path, abstraction_path, options, out);
    if (!abs) return out;
    workcell::Plan plan;
    if (options.fast_share) {
      auto program = workcell::with_fast_share(loaded.scenario->program, *options.fast_share);
      if (!program) {
        out.diagnostics.push_back(
            {.message = fmt::format("the task program cannot reach a fast share of {}",
                                    *options.fast_share),
             .file = scenario_path.string()});
        out.errors.push_back(headline(out.diagnostics.back()));
        return out;
      }
      loaded.scenario->program = std::move(*program);
    }
    try {
      plan = workcell::realize(loaded.scenario->program, options.seed, options.plan_duration);
    } catch (const std::length_error& e) {
      out.diagnostics.push_back({.message = e.what(), .file = scenario_path.string()});
      out.errors.push_back(headline(out.diagnostics.back()));
      return out;
    }
    out.cell =
        std::make_unique<Cell>(std::move(*loaded.scenario), std::move(*abs), std::move(plan));
    if (!options.calibration.empty()) {
      auto table = workcell::load_calibration_for(options.calibration.string(),
                                                  out.cell->abstraction, abstraction_path.string());
      if (!table.calibration) {
        out.cell.reset();
        out.diagnostics.push_back(std::move(table.diagnostic));
        out.errors.push_back(std::move(table.error));
        return out;
      }
      Cell& c = *out.cell;
      c.calibration = std::make_shared<const workcell::Calibration>(std::move(*table.calibration));
      workcell::DecisionOptions o;
      o.calibration = c.calibration;
      c.rule = std::make_unique<workcell::DecisionRule>(c.rule->with(o));
    }
  } catch (const std::exception& e) {
    out.cell.reset();
    out.diagnostics.push_back({.message = fmt::format("cannot load the cell: {}", e.what())});
    out.errors.push_back(headline(out.diagnostics.back()));
  }
  return out;
}

}  // namespace hrisk
