#pragma once
// hrisk predict --plot FILE: the picture of one decision. The prediction's trace (where the
// probability mass goes at each step, CollisionPredictor::trace), the arm now and at each step,
// the cells it sweeps while moving, the person and the verdict, gathered here and drawn by
// scripts/plot_predict.py (matplotlib).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/cell_setup.hpp"
#include "workcell/collision_predictor.hpp"

namespace hrisk::cli {

/// What the picture draws, as the JSON document plot_predict.py reads: the cell (workspace,
/// grid, robot geometry), the person, the arm's pose and its bad cells per step, the mass per
/// cell per step, and `verdict` (hrisk predict's JSON document, whose numbers the title shows).
nlohmann::ordered_json prediction_picture(
    const CellSetup& cell, const workcell::CollisionPredictor& predictor,
    const workcell::HumanState& human,
    const std::vector<std::pair<models::CellState, double>>& start,
    const workcell::RobotState& robot, const nlohmann::ordered_json& verdict);

/// Draws prediction_picture(...) into `target` (.png, .svg or .pdf) with scripts/plot_predict.py;
/// the error message, or nullopt.
[[nodiscard]] std::optional<std::string> plot_prediction(
    const CellSetup& cell, const workcell::CollisionPredictor& predictor,
    const workcell::HumanState& human,
    const std::vector<std::pair<models::CellState, double>>& start,
    const workcell::RobotState& robot, const nlohmann::ordered_json& verdict,
    const std::string& target);

}  // namespace hrisk::cli
