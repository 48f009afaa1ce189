// hrisk monitor: the online loop. Tracker samples in (stdin), one HALT/GO decision per tick
// out (stdout, JSON lines). Fail-safe: anything doubtful is HALT with a reason, never GO.
#include <iostream>
#include <string>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "api/monitor.hpp"
#include "cli/cell_setup.hpp"
#include "cli/cli_options.hpp"
#include "cli/commands.hpp"

namespace hrisk::cli {

namespace {

struct MonitorCommand {
  std::string scenario, abstraction;
  std::uint64_t seed = 1;
  double deadline_ms = 0;   // 0: dt
  double max_age = 0;       // s, 0: 1.5 dt
  double forget_after = 1;  // s
  double border = 0.5;      // m
  double plan_duration = 8 * 3600;
};

/// One decision as a JSON line (the schema docs/cli.md describes).
void print(const TickDecision& d) {
  nlohmann::ordered_json j;
  j["t"] = d.t;
  auto tracks = nlohmann::ordered_json::array();
  for (const auto& tr : d.tracks) {
    nlohmann::ordered_json tj{{"id", tr.id}};
    if (tr.probability) tj["probability"] = {(*tr.probability)[0], (*tr.probability)[1]};
    if (tr.latency_ms) tj["latency_ms"] = *tr.latency_ms;
    tj["verdict"] = tr.halt ? "HALT" : "GO";
    if (tr.halt) tj["reason"] = tr.reason;
    tracks.push_back(std::move(tj));
  }
  // A failure decided before its tick ended lists no tracks, after its reason.
  if (d.plan_time) j["tracks"] = std::move(tracks);
  j["decision"] = d.halt ? "HALT" : "GO";
  if (d.halt) j["reason"] = d.reason;
  if (d.plan_time)
    j["plan_time"] = *d.plan_time;
  else
    j["tracks"] = std::move(tracks);
  std::cout << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << std::endl;
}

int run_monitor(const MonitorCommand& o) {
  auto cell = load_cell(o.scenario, o.abstraction, o.seed, o.plan_duration);
  if (!cell) return 1;
  Monitor monitor(*cell->predictor, cell->scenario,
                  MonitorOptions{o.deadline_ms, o.max_age, o.forget_after, o.border});
  std::string line;
  std::size_t ln = 0;
  while (std::getline(std::cin, line))
    for (const auto& d : monitor.feed(line, ++ln)) print(d);
  if (auto d = monitor.finish()) print(*d);
  return 0;
}

}  // namespace

void register_monitor(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "monitor",
      "Online loop: tracker samples (t,id,x,y) on stdin, one HALT/GO per tick on stdout");
  auto o = std::make_shared<MonitorCommand>();
  cmd->add_option("--scenario", o->scenario, "scenario file (.yaml)")->required();
  cmd->add_option("--abstraction", o->abstraction, "abstraction file (.hra)")->required();
  cmd->add_option("--seed", o->seed, "seed of the plan's random dwell times (default 1)")
      ->check(seed());
  cmd->add_option("--deadline-ms", o->deadline_ms,
                  "a prediction slower than this halts, ms (default 0: dt)")
      ->check(real_in(0, 1e6));
  cmd->add_option("--max-age", o->max_age,
                  "a track not updated for this long halts, s (default 0: 1.5 dt)")
      ->check(real_in(0, 1e6));
  cmd->add_option("--forget-after", o->forget_after,
                  "forget a track unseen this long near the workspace border, s (default 1)")
      ->check(real_in(0, 1e6));
  cmd->add_option("--border", o->border, "width of the border band, m (default 0.5)")
      ->check(real_in(0, 1e3));
  cmd->callback([o, &exit_code] { exit_code = run_monitor(*o); });
}

}  // namespace hrisk::cli
