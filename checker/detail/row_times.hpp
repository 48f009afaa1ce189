#pragma once
// The kernel of every backward product: one row of a CSR matrix times a vector. Shared by
// checker/bounded_until.cpp and the distributed engine's own product (distributed/blocks.cpp),
// so that both sum in the same order and prefetch the same way.

#include <algorithm>

namespace hrisk::checker::detail {

/// How far ahead a product asks for the matrix's values and columns. The products stream
/// both arrays, and on these machines the prefetch saves 20-30 % of a product's time
/// (docs/benchmarks.md), while prefetching the gathered x entries saves nothing measurable.
inline constexpr int kStreamAhead = 2048;

/// Row s of the CSR matrix (outer, inner, value; nnz entries in all, nnz >= 1) times x,
/// summed in index order. A prefetch never faults; the clamp keeps the address inside the
/// arrays.
template <class Index>
inline double row_times(const Index* outer, const Index* inner, const double* value, Index nnz,
                        Index s, const double* x) {
  const Index room = nnz - 1 - outer[s];
  __builtin_prefetch(value + outer[s] + std::min<Index>(room, kStreamAhead / 8), 0, 0);
  __builtin_prefetch(inner + outer[s] + std::min<Index>(room, kStreamAhead / 4), 0, 0);
  double sum = 0.0;
  for (Index k = outer[s]; k < outer[s + 1]; ++k) sum += value[k] * x[inner[k]];
  return sum;
}

}  // namespace hrisk::checker::detail
