#include "checker/next.hpp"

#include <cstddef>

namespace hrisk::checker {

// One pass over the rows on all threads (OpenMP, as in bounded_until.cpp), in chunks of rows
// handed out dynamically so that a thread preempted by another process does not hold the
// others up; each row is summed by one thread in index order, so the result does not depend
// on the number of threads. Below 2^18 non-zeros (~0.2 ms) it stays on one thread.
std::vector<double> next(const models::TransitionMatrix& matrix, const models::StateSet& psi) {
  const auto n = static_cast<std::ptrdiff_t>(matrix.rows());
  std::vector<double> result(static_cast<std::size_t>(n), 0.0);
  const int* outer = matrix.outerIndexPtr();
  const int* inner = matrix.innerIndexPtr();
  const double* value = matrix.valuePtr();
  const bool parallel = matrix.nonZeros() >= (Eigen::Index{1} << 18);
#pragma omp parallel for schedule(dynamic, 4096) if (parallel)
  for (std::ptrdiff_t s = 0; s < n; ++s) {
    double sum = 0.0;
    for (int k = outer[s]; k < outer[s + 1]; ++k)
      if (psi[static_cast<std::size_t>(inner[k])]) sum += value[k];
    result[static_cast<std::size_t>(s)] = sum;
  }
  return result;
}

}  // namespace hrisk::checker
