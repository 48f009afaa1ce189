#pragma once
// A rank's rows of a MATMPIAIJ as PETSc stores them, for the engine's own loops: the diagonal
// block (the owned columns, local indices) and the off-diagonal block (the ghost columns,
// compressed to 0 .. ghosts-1), both CSR, and the scatter that brings a vector's ghost
// entries. The bounded products and the graph searches run over these arrays directly.

#include <vector>

#include "distributed/petsc.hpp"

namespace hrisk::distributed {

class Blocks {
 public:
  /// Views into P's arrays: P must outlive this and stay unchanged.
  explicit Blocks(Mat P);
  Blocks(const Blocks&) = delete;
  Blocks& operator=(const Blocks&) = delete;
  ~Blocks();

  struct Csr {
    const PetscInt* outer = nullptr;  // rows() + 1 offsets
    const PetscInt* inner = nullptr;  // columns
    const PetscScalar* value = nullptr;
    bool row_empty(PetscInt s) const { return outer[s] == outer[s + 1]; }
  };

  PetscInt rows() const { return rows_; }
  PetscInt ghosts() const { return ghosts_; }
  const Csr& diagonal() const { return diag_; }
  const Csr& off_diagonal() const { return off_; }

  /// A vector of P's row layout (for multiply() and gather()).
  VecHandle vec() const;

  /// The ghost entries of x (P's row layout), indexed as the off-diagonal block's columns.
  /// Collective.
  std::vector<PetscScalar> gather(Vec x);

  /// y[s] = (P x)[s] for the owned rows s in `rows` (local indices, ascending); y's other
  /// entries are left as they are. x and y have P's row layout and are distinct. Collective:
  /// every rank calls it, with its own rows (possibly none). The ghost entries travel while
  /// the diagonal block is multiplied; each row's value is its diagonal block's sum plus its
  /// off-diagonal block's, each in column order: at one rank, the serial engine's sum bit
  /// for bit.
  void multiply(Vec x, const std::vector<PetscInt>& rows, Vec y);

 private:
  Mat matrix_ = nullptr, diag_mat_ = nullptr, off_mat_ = nullptr;
  PetscInt rows_ = 0, ghosts_ = 0;
  Csr diag_, off_;
  PetscInt diag_nnz_ = 0, off_nnz_ = 0;
  VecHandle ghost_;
  IsHandle ghost_is_;
  ScatterHandle scatter_;
};

}  // namespace hrisk::distributed
