#pragma once
// Internal to the hydro module: PETSc error codes -> C++ exceptions naming the failed call.
#include <string>

#include <petscsys.h>

#include "jamflow/hydro/resistance_system.hpp"

namespace jamflow::hydro::detail {

inline void check_petsc(PetscErrorCode ierr, const char* call) {
  if (ierr == 0) return;
  const char* text = nullptr;
  PetscErrorMessage(ierr, &text, nullptr);
  throw PetscCallError(std::string("PETSc call failed: ") + call + ": " + (text ? text : "unknown error"));
}

}  // namespace jamflow::hydro::detail

#define JF_PETSC(call) ::jamflow::hydro::detail::check_petsc((call), #call)
