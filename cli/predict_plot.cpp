#include "cli/predict_plot.hpp"

#include <filesystem>

#include "base/output_file.hpp"
#include "cli/scripts.hpp"

namespace hrisk::cli {

nlohmann::ordered_json prediction_picture(
    const CellSetup& cell, const workcell::CollisionPredictor& predictor,
    const workcell::HumanState& human,
    const std::vector<std::pair<models::CellState, double>>& start,
    const workcell::RobotState& robot, const nlohmann::ordered_json& verdict) {
  using Json = nlohmann::ordered_json;
  const auto& sc = cell.scenario;
  const workcell::PredictionTrace t = predictor.trace(start, robot);
  const auto& g = cell.robot.geometry();
  Json j;
  j["scenario"] = sc.name;
  j["workspace"] = {sc.workspace.x_min, sc.workspace.x_max, sc.workspace.y_min, sc.workspace.y_max};
  j["dx"] = sc.dx;
  j["dt"] = sc.dt;
  j["steps"] = predictor.options().steps;
  j["threshold"] = sc.halt_threshold;
  j["impact_rule"] =
      sc.impact_rule == workcell::ImpactRule::robot_speed ? "robot_speed" : "relative_speed";
  j["robot"] = {{"base", {g.base.x(), g.base.y()}},
                {"link_width", g.link_width},
                {"inflation", cell.robot.inflation()}};
  j["human"] = {human.x, human.y, human.vx, human.vy};
  Json steps = Json::array();
  for (std::size_t k = 0; k < t.poses.size(); ++k) {
    const auto link = cell.robot.link(t.poses[k]);
    Json cells = Json::array();
    for (const auto& c : t.robot_cells[k].cells()) cells.push_back({c.i, c.j});
    Json mass = Json::array();
    for (const auto& m : t.steps[k]) mass.push_back({m.i, m.j, m.mass, m.bad});
    steps.push_back({{"k", k},
                     {"tip", {link.tip.x(), link.tip.y()}},
                     {"robot_cells", std::move(cells)},
                     {"mass", std::move(mass)}});
  }
  j["trace"] = std::move(steps);
  j["traced"] = {{"bad", t.prediction.bad},
                 {"upper", t.prediction.upper()},
                 {"status", workcell::to_string(t.prediction.status)},
                 {"decided_by", t.prediction.decided_by}};
  j["verdict"] = verdict;
  return j;
}

std::optional<std::string> plot_prediction(
    const CellSetup& cell, const workcell::CollisionPredictor& predictor,
    const workcell::HumanState& human,
    const std::vector<std::pair<models::CellState, double>>& start,
    const workcell::RobotState& robot, const nlohmann::ordered_json& verdict,
    const std::string& target) {
  // The data beside the target, for the script, removed once drawn.
  const nlohmann::ordered_json picture =
      prediction_picture(cell, predictor, human, start, robot, verdict);
  if (picture["trace"].empty())
    return target + ": error: nothing to draw: the prediction did not run (" +
           picture["traced"]["status"].get<std::string>() + ": " +
           picture["traced"]["decided_by"].get<std::string>() + ")";
  const std::filesystem::path data = base::temporary_path(target, ".json");
  if (auto e = base::write_file(data, picture.dump())) return e;
  auto error = draw_plot("plot_predict.py", target, {data.string()});
  std::error_code ec;
  std::filesystem::remove(data, ec);
  return error;
}

}  // namespace hrisk::cli
