// Embedding hrisk's predictor in a controller: load the robot cell once, then ask for a HALT/GO
// decision for the people the tracker sees. Run from the project root with no arguments, it
// uses the bundled shoe cell (its abstraction shoe-5cm.hra if it is there, else built from the
// motion model in 0.7 s) and a person standing 1 m from the base on the fast move's arc.
//
//   predict_person [SCENARIO ABSTRACTION X Y VX VY PLAN_TIME]
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "api/cell.hpp"

int main(int argc, char** argv) {
  if (argc != 1 && argc != 8) {
    std::fprintf(stderr, "usage: %s [SCENARIO ABSTRACTION X Y VX VY PLAN_TIME]\n", argv[0]);
    return 2;
  }
  std::string scenario = "examples/shoe-cell.yaml";
  std::string abstraction =
      std::filesystem::exists("shoe-5cm.hra") ? "shoe-5cm.hra" : "examples/motion-model-0.33.json";
  hrisk::workcell::HumanState person{1.29, 2.21, 0, 0};
  double plan_time = 3.5;  // the fast move from the conveyor to the laser (plan seed 1)
  if (argc == 8) {
    scenario = argv[1];
    abstraction = argv[2];
    person = {std::atof(argv[3]), std::atof(argv[4]), std::atof(argv[5]), std::atof(argv[6])};
    plan_time = std::atof(argv[7]);
  }
  const hrisk::LoadedCell loaded = hrisk::load_cell(scenario, abstraction);
  for (const auto& w : loaded.warnings) std::fprintf(stderr, "%s\n", w.c_str());
  if (!loaded) {
    for (const auto& e : loaded.errors) std::fprintf(stderr, "%s\n", e.c_str());
    return 1;
  }
  const hrisk::Decision d = loaded.cell->decide({person}, plan_time);
  std::printf("%s P(impact) in [%.6g, %.6g]%s%s\n", d.halt ? "HALT" : "GO", d.lower, d.upper,
              d.halt ? ": " : "", d.message.c_str());
  return 0;
}
