#pragma once
// Internal to the hydro module: PETSc error codes -> C++ exceptions naming the failed call.
#include <string>

#include <petscsys.h>

#include "jamflow/hydro/petsc_errors.hpp"

namespace jamflow::hydro::detail {

inline void check_petsc(PetscErrorCode ierr, const char* call) {
  if (ierr == 0) return;
  const char* text = nullptr;
  PetscErrorMessage(ierr, &text, nullptr);
  // PETSc's own reason (recorded by record_petsc_errors) says more than the code's text.
  const std::string reason = take_petsc_error_message();
  throw PetscCallError(std::string("PETSc call failed: ") + call + ": " + (text ? text : "unknown error") +
                       (reason.empty() ? "" : ": " + reason));
}

}  // namespace jamflow::hydro::detail

#define JF_PETSC(call) ::jamflow::hydro::detail::check_petsc((call), #call)
