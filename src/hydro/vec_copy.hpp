#pragma once
// Internal to the hydro module: local parts of PETSc vectors to and from plain arrays.
#include <algorithm>

#include <petscvec.h>

#include "petsc_check.hpp"

namespace jamflow::hydro::detail {

inline void copy_into_vec(const double* src, Vec v) {
  PetscInt n = 0;
  PetscScalar* a = nullptr;
  JF_PETSC(VecGetLocalSize(v, &n));
  JF_PETSC(VecGetArrayWrite(v, &a));
  std::copy(src, src + n, a);
  JF_PETSC(VecRestoreArrayWrite(v, &a));
}

inline void copy_from_vec(Vec v, double* dst) {
  PetscInt n = 0;
  const PetscScalar* a = nullptr;
  JF_PETSC(VecGetLocalSize(v, &n));
  JF_PETSC(VecGetArrayRead(v, &a));
  std::copy(a, a + n, dst);
  JF_PETSC(VecRestoreArrayRead(v, &a));
}

}  // namespace jamflow::hydro::detail
