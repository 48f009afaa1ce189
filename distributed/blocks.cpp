#include "distributed/blocks.hpp"

#include "checker/detail/row_times.hpp"

namespace hrisk::distributed {

Blocks::Blocks(Mat P) : matrix_(P) {
  const PetscInt* garray = nullptr;
  ok(MatMPIAIJGetSeqAIJ(P, &diag_mat_, &off_mat_, &garray), "MatMPIAIJGetSeqAIJ");
  PetscBool done;
  ok(MatGetRowIJ(diag_mat_, 0, PETSC_FALSE, PETSC_FALSE, &rows_, &diag_.outer, &diag_.inner, &done),
     "MatGetRowIJ");
  PetscInt off_rows;
  ok(MatGetRowIJ(off_mat_, 0, PETSC_FALSE, PETSC_FALSE, &off_rows, &off_.outer, &off_.inner, &done),
     "MatGetRowIJ");
  ok(MatSeqAIJGetArrayRead(diag_mat_, &diag_.value), "MatSeqAIJGetArrayRead");
  ok(MatSeqAIJGetArrayRead(off_mat_, &off_.value), "MatSeqAIJGetArrayRead");
  diag_nnz_ = diag_.outer[rows_];
  off_nnz_ = off_.outer[rows_];
  ok(MatGetSize(off_mat_, nullptr, &ghosts_), "MatGetSize");
  VecHandle global = vec();
  ok(VecCreateSeq(PETSC_COMM_SELF, ghosts_, ghost_.out()), "VecCreateSeq");
  ok(ISCreateGeneral(PETSC_COMM_SELF, ghosts_, garray, PETSC_COPY_VALUES, ghost_is_.out()),
     "ISCreateGeneral");
  ok(VecScatterCreate(global.get(), ghost_is_.get(), ghost_.get(), nullptr, scatter_.out()),
     "VecScatterCreate");
}

Blocks::~Blocks() {
  PetscBool done;
  MatSeqAIJRestoreArrayRead(diag_mat_, &diag_.value);
  MatSeqAIJRestoreArrayRead(off_mat_, &off_.value);
  MatRestoreRowIJ(diag_mat_, 0, PETSC_FALSE, PETSC_FALSE, &rows_, &diag_.outer, &diag_.inner,
                  &done);
  PetscInt off_rows;
  MatRestoreRowIJ(off_mat_, 0, PETSC_FALSE, PETSC_FALSE, &off_rows, &off_.outer, &off_.inner,
                  &done);
}

VecHandle Blocks::vec() const {
  VecHandle v;
  ok(MatCreateVecs(matrix_, v.out(), nullptr), "MatCreateVecs");
  return v;
}

std::vector<PetscScalar> Blocks::gather(Vec x) {
  ok(VecScatterBegin(scatter_.get(), x, ghost_.get(), INSERT_VALUES, SCATTER_FORWARD),
     "VecScatterBegin");
  ok(VecScatterEnd(scatter_.get(), x, ghost_.get(), INSERT_VALUES, SCATTER_FORWARD),
     "VecScatterEnd");
  const PetscScalar* g;
  ok(VecGetArrayRead(ghost_.get(), &g), "VecGetArrayRead");
  std::vector<PetscScalar> out(g, g + ghosts_);
  ok(VecRestoreArrayRead(ghost_.get(), &g), "VecRestoreArrayRead");
  return out;
}

void Blocks::multiply(Vec x, const std::vector<PetscInt>& rows, Vec y) {
  using checker::detail::row_times;
  // Two passes, as PETSc's MatMult: the diagonal block while the ghost entries travel, then
  // the off-diagonal block. Each pass gathers from half of what one pass over both blocks
  // would (on a random model at two ranks: the rank's x, then its ghosts), which is what
  // makes large models fast: on r5m (x of 40 MB) one pass over both blocks was 25-50 %
  // slower, on rand1m (8 MB) 12-15 % faster (docs/distributed.md).
  ok(VecScatterBegin(scatter_.get(), x, ghost_.get(), INSERT_VALUES, SCATTER_FORWARD),
     "VecScatterBegin");
  const PetscScalar* in;
  PetscScalar* out;
  ok(VecGetArrayRead(x, &in), "VecGetArrayRead");
  ok(VecGetArray(y, &out), "VecGetArray");
  const Csr &d = diag_, &o = off_;
  if (diag_nnz_ == 0) {
    for (PetscInt s : rows) out[s] = 0.0;
  } else {
    for (PetscInt s : rows) out[s] = row_times(d.outer, d.inner, d.value, diag_nnz_, s, in);
  }
  ok(VecRestoreArrayRead(x, &in), "VecRestoreArrayRead");
  ok(VecScatterEnd(scatter_.get(), x, ghost_.get(), INSERT_VALUES, SCATTER_FORWARD),
     "VecScatterEnd");
  if (off_nnz_ > 0) {
    const PetscScalar* ghost;
    ok(VecGetArrayRead(ghost_.get(), &ghost), "VecGetArrayRead");
    for (PetscInt s : rows)
      if (!o.row_empty(s)) out[s] += row_times(o.outer, o.inner, o.value, off_nnz_, s, ghost);
    ok(VecRestoreArrayRead(ghost_.get(), &ghost), "VecRestoreArrayRead");
  }
  ok(VecRestoreArray(y, &out), "VecRestoreArray");
}

}  // namespace hrisk::distributed
