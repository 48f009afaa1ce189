#pragma once
// The one step-limit rule of both engines (hrisk check and hrisk-mpi): every operator with a
// step bound (F<=k, G<=k, U[a,b], U[a,inf), C<=k, I=k) runs its matrix-vector products until
// the bound or a fixed point (an iterate equal to the previous one in every double: every later
// one is equal, so the answer is exact), and at most limit() of them; a bound that needs more
// is refused with message(), the same text from both engines.

#include <cstdint>
#include <string>

namespace hrisk::checker {

/// The work a step bound may take on one model.
struct StepLimit {
  std::uint64_t transitions = 0;  ///< non-zeros of the transition matrix
  std::uint64_t states = 0;
  std::uint64_t max_work = 0;  ///< matrix entries visited in all (--max-work)

  /// The products allowed: max_work / (transitions + states), and at least 1000.
  std::uint64_t limit() const;
  /// The refusal of a bound of `bound` steps that reached no fixed point within limit().
  std::string message(std::uint64_t bound) const;
};

/// A step bound given as a number (R [ C<=k ], R [ I=k ]) as a count of steps, saturated at
/// 2^64 - 1 (the bound is refused long before it matters).
std::uint64_t step_count(double bound);

}  // namespace hrisk::checker
