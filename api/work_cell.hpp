#pragma once
// The robot cell as a controller links it: opaque (its scenario, abstraction, plan and predictor
// stay behind a pointer), value types in and out. Load it once, then each tick: decide for the
// people the tracker sees and the robot's state (the one decision rule, workcell/decide.hpp), or
// run a monitor over a line stream; call watchdog() on the controller's own clock when no
// complete tick came for max_age(). Nothing here prints, exits or throws.

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "api/monitor.hpp"
#include "workcell/decide.hpp"

namespace hrisk {

struct CellOptions;
struct Cell;

class WorkCell {
 public:
  /// A loaded cell, or the reasons it could not be loaded (`file:line:col: error: ...`).
  struct Loaded;
  /// Loads a scenario (.yaml) and its abstraction (.hra, or a motion model .json built on the
  /// scenario's grid); see hrisk::load_cell.
  [[nodiscard]] static Loaded load(const std::filesystem::path& scenario,
                                   const std::filesystem::path& abstraction);
  [[nodiscard]] static Loaded load(const std::filesystem::path& scenario,
                                   const std::filesystem::path& abstraction,
                                   const CellOptions& options);

  WorkCell(WorkCell&&) noexcept;
  WorkCell& operator=(WorkCell&&) noexcept;
  ~WorkCell();

  /// HALT or GO for `people` with the robot in state `robot` (its mode, and its plan time or
  /// committed trajectory): the reason, the union bound of P(any of them is hit), each person's
  /// decision. Fail-safe; may run from several threads.
  [[nodiscard]] workcell::Decision decide(std::span<const workcell::PersonSeen> people,
                                          const workcell::RobotInput& robot) const noexcept;
  /// The HALT for a tracker silent for `silence` s (call it when no complete tick came for
  /// max_age() on your clock).
  [[nodiscard]] workcell::Decision watchdog(double silence) const;
  /// A monitor over a line stream (api/monitor.hpp); the cell must outlive it.
  [[nodiscard]] Monitor monitor(MonitorOptions options = {}) const;

  [[nodiscard]] double dt() const;         ///< s, the tracker period the cell was built for
  [[nodiscard]] double threshold() const;  ///< θ
  [[nodiscard]] double max_age() const;    ///< s
  /// The task program's duration realised (plan times in [0, plan_duration()]).
  [[nodiscard]] double plan_duration() const;

 private:
  explicit WorkCell(std::unique_ptr<Cell> cell);
  std::unique_ptr<Cell> cell_;
};

struct WorkCell::Loaded {
  std::unique_ptr<WorkCell> cell;   ///< null when it could not be loaded
  std::vector<std::string> errors;  ///< formatted, with carets where located
  std::vector<std::string> warnings;
  explicit operator bool() const { return cell != nullptr; }
};

}  // namespace hrisk
