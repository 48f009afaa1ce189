// The opaque robot cell (api/work_cell.hpp) over api/cell.hpp's Cell.
#include "api/work_cell.hpp"

#include <utility>

#include "api/cell.hpp"

namespace hrisk {

WorkCell::WorkCell(std::unique_ptr<Cell> cell) : cell_(std::move(cell)) {}
WorkCell::WorkCell(WorkCell&&) noexcept = default;
WorkCell& WorkCell::operator=(WorkCell&&) noexcept = default;
WorkCell::~WorkCell() = default;

WorkCell::Loaded WorkCell::load(const std::filesystem::path& scenario,
                                const std::filesystem::path& abstraction) {
  return load(scenario, abstraction, CellOptions{});
}

WorkCell::Loaded WorkCell::load(const std::filesystem::path& scenario,
                                const std::filesystem::path& abstraction,
                                const CellOptions& options) {
  LoadedCell loaded = load_cell(scenario, abstraction, options);
  Loaded out;
  out.errors = std::move(loaded.errors);
  out.warnings = std::move(loaded.warnings);
  if (loaded.cell) out.cell.reset(new WorkCell(std::move(loaded.cell)));
  return out;
}

workcell::Decision WorkCell::decide(std::span<const workcell::PersonSeen> people,
                                    const workcell::RobotInput& robot) const noexcept {
  return cell_->rule->decide(people, robot);
}

workcell::Decision WorkCell::watchdog(double silence) const {
  return cell_->rule->watchdog(silence);
}

Monitor WorkCell::monitor(MonitorOptions options) const { return Monitor(*cell_->rule, options); }

double WorkCell::dt() const { return cell_->scenario.dt; }
double WorkCell::threshold() const { return cell_->rule->threshold(); }
double WorkCell::max_age() const { return cell_->rule->max_age(); }
double WorkCell::plan_duration() const { return cell_->plan.duration(); }

}  // namespace hrisk
