#include "checker/step_limit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrisk::checker {

std::uint64_t StepLimit::limit() const {
  const std::uint64_t entries = std::max<std::uint64_t>(1, transitions + states);
  return std::max<std::uint64_t>(1000, max_work / entries);
}

std::string StepLimit::message(std::uint64_t bound) const {
  return "a step bound of " + std::to_string(bound) + " needs more than " +
         std::to_string(limit()) + " matrix-vector products on this model (" +
         std::to_string(transitions) +
         " transitions) and no fixed point ended them sooner; raise --max-work (now " +
         std::to_string(max_work) + " matrix entries) if that is meant";
}

std::uint64_t step_count(double bound) {
  constexpr auto most = std::numeric_limits<std::uint64_t>::max();
  if (!(bound > 0)) return 0;
  if (bound >= 18446744073709551616.0) return most;  // 2^64
  return static_cast<std::uint64_t>(bound);
}

}  // namespace hrisk::checker
