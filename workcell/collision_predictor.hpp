#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "models/cell_transitions.hpp"
#include "workcell/occupancy.hpp"
#include "workcell/robot.hpp"
#include "workcell/robot_motion.hpp"
#include "workcell/scenario.hpp"
#include "workcell/task_program.hpp"

namespace hrisk::workcell {

/// What makes a state bad, and when to stop. The defaults are the paper's question (the plan,
/// relative speed, instants); predictor_options(scenario) gives a scenario's.
struct PredictorOptions {
  std::size_t steps = 3;  ///< m: the horizon (Scenario::steps)
  /// The robot's motion judged: the plan, or the plan for go_time then the brake.
  workcell::Question question = workcell::Question::plan;
  workcell::GoTiming go;  ///< go_commitment: latency, go_time, resume, braking
  /// bad = occupied & relspeed > relspeed_threshold (relative_speed), or the cell is covered
  /// by a part of the link faster than robot_speed_threshold (robot_speed: `moving`).
  workcell::ImpactRule impact = workcell::ImpactRule::relative_speed;
  double relspeed_threshold = 0.25;     ///< m/s
  double robot_speed_threshold = 0.25;  ///< m/s
  double halt_threshold = 0.05;         ///< HALT when the impact probability can reach this
  bool swept = false;                   ///< occupied over [t, t + dt], not only at t
  double sweep_tolerance = 0;           ///< m (workcell::swept_occupancy)
  /// The person's motion inside a step (with `swept` and the robot-speed rule): a state at step
  /// k ≥ 1 is also bad when its in-step segment, widened (InStepWidening), meets the moving
  /// cells of step k − 1 (RobotEnvironmentOptions::in_step; docs/prediction.md).
  bool in_step = false;
  double human_max_acceleration = 3.5;  ///< m/s², bounds the path's bend inside a step
  /// The in-step tests from tables (true): each velocity cell's segment precomputed as the
  /// cells it meets (translated by P; exact, see CollisionPredictor::Tables), the robot's
  /// cells of each step as summed-area counts, and the states sorted by mass with a stable
  /// radix sort. false: the reference, as the rule came (segment by segment with
  /// segment_meets, row by row, std::stable_sort); the predictions are the same, bit for bit
  /// (tests/workcell/in_step_tables_test.cpp).
  bool in_step_tables = true;
  bool early_exit = true;       ///< stop as soon as the verdict is known
  bool safe_absorption = true;  ///< absorb mass that cannot reach the robot any more
  /// The last step by row sums: the successors of a state at step m - 1 are not classified
  /// one by one; their occupied mass is summed per row of the kernel from prefix sums over
  /// the robot's cell intervals, less the few occupied cells where the relative speed is
  /// below the threshold (found from the robot's velocity field). Only on aligned grids
  /// (dp = V' for every successor); equal to the successor-by-successor sum up to rounding
  /// (~1e-15; tested).
  bool row_sums = true;
  /// Finite-state-projection pruning: a state whose mass is below drop_fraction·θ is not
  /// expanded; its mass is carried in the upper bound (Prediction::dropped). The verdict stays
  /// the exact one: when bad + truncation stays below θ but the dropped mass could reach it,
  /// the prediction is run again without dropping (Prediction::refined). 0: off.
  double drop_fraction = 0;
  /// The most states and successors one prediction may classify or build (Prediction::
  /// states_touched plus the states kept for the next step): beyond it the prediction stops
  /// with status over_budget, a HALT, within ~0.4 s. The shoe cell's predictions touch at most
  /// ~1.6e5 (5 steps, no early exit, 75 states near the arm); a horizon of 11 steps on its
  /// 5 cm grid would touch 7e8 (30 s, 1 GB).
  std::size_t max_work = 2'000'000;
};

/// Why a prediction could not be made. Anything but `ok` is a HALT with the bounds [0, 1]: the
/// real-time path answers every state, the ones it cannot represent included.
enum class PredictionStatus : std::uint8_t {
  ok,
  not_finite,              ///< a position, velocity, acceleration, weight or time is NaN or ±inf
  outside_velocity_range,  ///< a velocity beyond the abstraction's grid (velocity_radius)
  outside_grid,            ///< a position beyond the cells the propagation can index (±32767)
  outside_workspace,       ///< outside the scenario's workspace (set by api's Cell::decide)
  beyond_plan,             ///< a plan time before 0 or after the plan's end
  bad_distribution,        ///< weights negative, all zero or summing to more than 1
  out_of_memory,           ///< the propagation could not allocate its states
  over_budget,             ///< it would classify more than PredictorOptions::max_work states
  failed,                  ///< any other exception inside the propagation (a bug: reason says)
};
/// "ok", "not finite", "outside the velocity range", ...
const char* to_string(PredictionStatus status);

/// A person's continuous state: position (m), velocity (m/s), acceleration (m/s^2).
struct HumanState {
  double x = 0, y = 0, vx = 0, vy = 0, ax = 0, ay = 0;
};

/// One prediction. The impact probability lies in [bad, bad + truncation + undecided + dropped]:
/// `truncation` is the abstraction's mass that left its bounds (never renormalised), and
/// `undecided` the mass still in play when it stopped early (0 when it ran to the horizon).
struct Prediction {
  double bad = 0;
  double safe = 0;
  double truncation = 0;
  double undecided = 0;
  double dropped = 0;    ///< mass of states too light to expand (PredictorOptions::drop_fraction)
  bool refined = false;  ///< the pruned run was ambiguous: this is the exact one
  bool halt = false;
  /// Not ok: no propagation ran; halt is true, undecided is 1 (the bounds [0, 1]) and
  /// decided_by says why ("speed 9.1 m/s beyond the abstraction's 2.5 m/s", ...).
  PredictionStatus status = PredictionStatus::ok;
  std::string decided_by;     ///< "threshold reached", "cannot reach threshold", "horizon"
  std::size_t steps_run = 0;  ///< steps propagated (0: decided on the current state)
  /// Distinct (step, P, V, class) states visited, plus the successors classified directly at
  /// the last step (which are not built as states).
  std::size_t states_touched = 0;
  bool stopped_early = false;
  double upper() const { return bad + truncation + undecided + dropped; }
};

/// Where a prediction's probability mass went, step by step (CollisionPredictor::trace): what a
/// picture of a decision draws (`hrisk predict --plot`).
struct PredictionTrace {
  /// The mass of the states at step k in one position cell (i, j), and the part of it
  /// absorbed as bad there.
  struct CellMass {
    int i = 0, j = 0;
    double mass = 0, bad = 0;
  };
  /// Per step k = 0..m: the mass entering step k (absorbed as bad or safe there, or still in
  /// play), per position cell, sorted by (i, j). Mass absorbed at an earlier step is not in it.
  std::vector<std::vector<CellMass>> steps;
  /// Per step: the robot's cells where a state can be bad (occupied with the relative-speed
  /// rule, moving with the robot-speed rule; swept over the step when the scenario sweeps).
  std::vector<CellSet> robot_cells;
  /// Per step k: the arm's joints at k·dt of the motion judged (the question's, from the state).
  std::vector<JointState> poses;
  /// The traced run's own result: to the horizon, no early exit, no pruning, each step's
  /// successors one by one (no row sums: equal to the predictor's up to rounding, ~1e-15).
  Prediction prediction;
};

/// The collision fast path (DESIGN.md §4): from the current human cell state, propagate the
/// distribution forward over the abstraction's on-the-fly DTMC with two absorbing states,
/// *bad* (mass entering a state that is occupied by the inflated robot at that step with a
/// relative speed above the threshold) and *safe* (mass from which the reachable region of its
/// class cannot meet the robot's occupancy in the remaining steps), merging equal cell states
/// at each step, and stop as soon as the verdict is decided either way. The verdict is HALT
/// when the upper bound (bad + truncation + undecided) reaches the threshold: conservative,
/// the truncated mass is counted as possibly bad.
///
/// The atoms are computed exactly as workcell::RobotEnvironment computes them for the general
/// path (`P=? [ F<=m "impact" ]` on the exported local DTMC gives `bad`; tested).
class CollisionPredictor {
 public:
  /// Keeps references to `transitions`, `robot` and `plan`: they must outlive the predictor.
  /// Builds its per-(V, class) tables once (reachable boxes, row prefix sums, successors by
  /// mass; for the shoe cell 9 MB in 0.06 s at 5 cm, 0.28 GB in 2.2 s at 2 cm); copies share
  /// them. predict() is const and may run from several threads.
  CollisionPredictor(const models::CellTransitions& transitions, const workcell::PlanarRobot& robot,
                     const workcell::Plan& plan, PredictorOptions options);
  /// The same cell with other options, sharing `other`'s tables when the horizon is the same.
  CollisionPredictor(const CollisionPredictor& other, PredictorOptions options);

  /// From one cell state, the robot running at plan time t0.
  ///
  /// No predict() throws: a state, weight or time the predictor cannot represent, and any
  /// failure inside (memory included), is a Prediction whose status says why and whose verdict
  /// is HALT (the real-time path must answer every tick).
  Prediction predict(const models::CellState& start, double t0) const noexcept;
  /// From a distribution over cell states (e.g. a measurement spread by noise).
  Prediction predict(const std::vector<std::pair<models::CellState, double>>& start,
                     double t0) const noexcept;
  /// From the robot's actual state (braking, at rest or resuming: what a GO commits to
  /// starts from there).
  Prediction predict(const models::CellState& start,
                     const workcell::RobotState& robot) const noexcept;
  Prediction predict(const std::vector<std::pair<models::CellState, double>>& start,
                     const workcell::RobotState& robot) const noexcept;
  /// From a continuous state (a tracker's estimate): checked for finiteness, then mapped to its
  /// cell (cell_state_of).
  Prediction predict(const HumanState& human, const workcell::RobotState& robot) const noexcept;

  /// The same prediction as predict(human, robot), run to the horizon without early exit,
  /// pruning or row sums, recording where the mass went (PredictionTrace); for pictures and
  /// explanations, not for the real-time path (predict() never traces and costs nothing for
  /// it). A state predict() cannot represent gives a trace without steps and its Prediction;
  /// so does a traced run over `max_work` (0: 20 times PredictorOptions::max_work; status
  /// over_budget) or out of memory.
  PredictionTrace trace(const HumanState& human, const workcell::RobotState& robot,
                        std::size_t max_work = 0) const;
  /// The same from a distribution over cell states (noisy_start).
  PredictionTrace trace(const std::vector<std::pair<models::CellState, double>>& start,
                        const workcell::RobotState& robot, std::size_t max_work = 0) const;

  /// For a person at p whose velocity is not known yet (a first sighting): whether, walking
  /// straight at up to max_speed from now, they could touch the robot during the horizon
  /// while it moves faster than the robot-speed threshold (the relative-speed rule: at all) —
  /// the worst case over every velocity, checked every Δt/20 against the link's clearance
  /// (inflated) and the motion's speed bound. Conservative; no probability. `head_start`: s
  /// the person has been walking already since they were at p (a track not seen this tick).
  bool may_reach(const Eigen::Vector2d& p, double max_speed, const workcell::RobotState& robot,
                 double head_start = 0) const;

  /// s of the robot's motion a prediction reads: (steps + 1)·dt from now (the last step's
  /// sweep, and may_reach, run through it).
  double horizon() const;
  /// Plan seconds after robot.plan_time that a prediction from `robot` reads: the plan time
  /// its motion (the question's, from that state) reaches at horizon(); less than horizon()
  /// when a GO ends in braking. A trajectory (RobotState::trajectory) must cover this much.
  double plan_read(const workcell::RobotState& robot) const;

  const PredictorOptions& options() const { return options_; }
  /// Memory of the per-(V, class) tables built at construction (reachable boxes, row sums).
  std::size_t table_bytes() const;

  struct Tables;  // an implementation detail of collision_predictor.cpp (named there only)

 private:
  /// A HALT with its status when `start` or `robot` cannot be predicted, nullopt otherwise.
  std::optional<Prediction> unrepresentable(
      const std::vector<std::pair<models::CellState, double>>& start,
      const workcell::RobotState& robot) const;
  /// The propagation itself (may throw: predict() turns that into a status).
  Prediction propagate(const std::vector<std::pair<models::CellState, double>>& start,
                       const workcell::RobotState& robot) const;
  /// The robot's motion over the horizon that the question judges, from its state now.
  workcell::RobotMotion motion_from(const workcell::RobotState& robot) const;
  const models::CellTransitions& transitions_;
  const workcell::PlanarRobot& robot_;
  const workcell::Plan& plan_;
  PredictorOptions options_;
  std::shared_ptr<const Tables> tables_;
};

/// A scenario's predictor: its horizon, question, braking, impact rule, thresholds, sweep.
PredictorOptions predictor_options(const workcell::Scenario& scenario);

/// The cell state of a continuous human state (p in m, v in m/s, a in m/s^2) on the grid of
/// `transitions`: position cells [i dx, (i+1) dx), velocity and acceleration cells centred on
/// integer multiples of transitions.dv() and transitions.da(). Saturating: a coordinate beyond
/// ±2^30 cells (or NaN) maps to ±2^30, a cell outside every grid, which predict() reports.
models::CellState cell_state_of(const models::CellTransitions& transitions, double x, double y,
                                double vx, double vy, double ax = 0, double ay = 0);

/// The start distribution of a tracked person whose every sampled position carries independent
/// Gaussian noise of `sigma` m per axis, the velocity differenced from the last two samples
/// `spacing` s apart (the monitor's estimate): the true position is the estimate minus the last
/// sample's error e1, the true velocity the estimate minus (e1 - e0) / spacing, so the two are
/// correlated. Each error is integrated by 3-point Gauss–Hermite quadrature (nodes 0, ±√3σ,
/// weights 2/3, 1/6: the Gaussian's moments up to the fifth; 81 points for the two axes), each
/// point mapped to its cell (cell_state_of), equal cells merged; the weights sum to 1. An
/// approximation of the pushforward of the error's law, not a worst case over it: it makes the
/// prediction the model's probability given the measurement rather than given the point.
/// Velocity cells are clamped to the abstraction's range (a true velocity beyond it is outside
/// the model; only the noise took the point there); the acceleration cell is the estimate's.
/// sigma = 0, an estimate that is not finite, or one whose own velocity cell is beyond the
/// range: the point's cell with weight 1 (predict() then says why it refuses). sigma or spacing
/// not a finite number (sigma ≥ 0, spacing > 0): empty, which predict() refuses.
std::vector<std::pair<models::CellState, double>> noisy_start(
    const models::CellTransitions& transitions, const HumanState& estimate, double sigma,
    double spacing);

}  // namespace hrisk::workcell
