// Feeds an abstraction file (.hra) to abstraction::parse_abstraction twice: as it is, and with
// its magic, version, payload size and both checksums made right, so that mutations reach the
// header's consistency checks and the tables instead of stopping at a checksum mismatch. A file
// that loads is then read as the predictor reads it: the successors of a bounded number of
// (velocity, acceleration) classes, and one that loads with its checksums fixed is then used as
// a cell's abstraction: the one decision rule decides for a few people beside a moving arm, and
// a GO that is not a probability interval below θ is a finding (a poisoned table that the
// meaning checks let through).
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "abstraction/abstraction_file.hpp"
#include "abstraction/detail/hra_v3_checksum.hpp"
#include "abstraction/kernel_transitions.hpp"
#include "fuzz/fuzz_support.hpp"
#include "workcell/decide.hpp"

namespace {

using namespace hrisk::abstraction;

// The header's layout (abstraction/abstraction_file.cpp, docs/file-formats.md).
constexpr std::size_t kHeaderBytes = 256, kVersionAt = 8, kPayloadBytesAt = 136,
                      kPayloadChecksumAt = 208, kV2HeaderChecksumAt = 216,
                      kHeaderChecksumAt = 224;  // versions 3 and 4

template <class T>
void put(std::string& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
}

std::string with_valid_checksums(std::string b) {
  std::memcpy(b.data(), "HRISKABS", 8);
  std::uint32_t version = 0;
  std::memcpy(&version, b.data() + kVersionAt, 4);
  // Versions 2 and 3 keep theirs (the older checksum), anything else becomes the current one.
  if (version != 2 && version != 3) version = kAbstractionFileVersion;
  put(b, kVersionAt, version);
  put(b, kPayloadBytesAt, static_cast<std::uint64_t>(b.size() - kHeaderBytes));
  const auto checksum = version >= 4 ? file_checksum : detail::hra_v3_checksum;
  put(b, kPayloadChecksumAt, checksum(std::string_view(b).substr(kHeaderBytes)));
  const std::size_t at = version == 2 ? kV2HeaderChecksumAt : kHeaderChecksumAt;
  put(b, at, checksum({b.data(), at}));
  return b;
}

void use(const Abstraction& a) {
  const int nv = a.grid().velocity_radius(), na = a.grid().accel_radius();
  int budget = 4096;
  double sum = 0;
  for (int vx = -nv; vx <= nv && budget > 0; ++vx)
    for (int vy = -nv; vy <= nv && budget > 0; ++vy)
      for (int ax : {-na, 0, na})
        for (int ay : {-na, 0, na}) {
          if (--budget < 0 || !a.has_kernel(vx, vy, ax, ay)) continue;
          (void)a.pdf_of(vx, vy, ax, ay);
          for (const auto& s : a.successors(vx, vy, ax, ay)) sum += s.probability;
          sum += a.truncation(vx, vy, ax, ay) + a.error_estimate(vx, vy, ax, ay);
        }
  (void)sum;
}

// A one-link arm sweeping a quarter turn at the origin, on the abstraction's own grid.
void decide_with(const Abstraction& a) {
  namespace wc = hrisk::workcell;
  const auto& g = a.grid();
  if (g.velocity_radius() > 40 || g.dx() < 0.05 || g.dx() > 1 || g.dt() < 0.05 || g.dt() > 2)
    return;
  wc::Scenario scenario;
  scenario.workspace = {-3, 3, -3, 3};
  scenario.dt = g.dt();
  scenario.dx = g.dx();
  wc::TaskProgram program;
  program.stations = {{"a", {0, 1.0}}, {"b", {1.57, 1.0}}};
  program.limits = {{1.57, 3.14}, {0.5, 1.0}};
  program.phases = {{wc::Phase::Kind::move, "go", 1, wc::SpeedClass::fast, 0, 0},
                    {wc::Phase::Kind::move, "back", 0, wc::SpeedClass::fast, 0, 0}};
  const wc::Plan plan = wc::realize(program, 1, 60);
  const wc::PlanarRobot robot{wc::RobotGeometry{Eigen::Vector2d(0, 0), 0.1, 0.2, 1.5}, 0.2};
  const KernelTransitions transitions(a, 3);
  wc::PredictorOptions o;
  o.steps = 2;
  o.max_work = 20000;
  const wc::CollisionPredictor predictor(transitions, robot, plan, o);
  const wc::DecisionRule rule(transitions, predictor, scenario, plan);
  for (const auto& [x, y, vx, vy] :
       {std::array{1.2, 0.3, -0.5, 0.2}, std::array{0.6, 0.9, 0.0, 0.0},
        std::array{-1.0, 1.0, 1.0, -0.4}}) {
    const wc::PersonSeen person{"p", {x, y, vx, vy}, 3, 0, {}};
    const auto d = rule.decide({&person, 1}, {wc::RobotMode::running, 0.5, 1, std::nullopt});
    if (!d.halt && (!std::isfinite(d.lower) || !std::isfinite(d.upper) || d.lower < 0 ||
                    d.lower > d.upper || d.upper >= rule.threshold()))
      std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = hrisk::fuzz::as_text(data, size);
  auto load = parse_abstraction("fuzz.hra", bytes);
  if (load.abstraction) use(*load.abstraction);
  if (size < kHeaderBytes) return 0;
  auto fixed =
      parse_abstraction("fuzz.hra (checksums fixed)", with_valid_checksums(std::string(bytes)));
  if (fixed.abstraction) {
    use(*fixed.abstraction);
    decide_with(*fixed.abstraction);
  }
  return 0;
}
