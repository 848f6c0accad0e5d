#pragma once
// PETSc's errors as jamflow's one-line messages. PETSc's default handler prints a
// multi-line block at every failed call, before jamflow can say what went wrong; here that
// handler is replaced by one that records PETSc's own (innermost) message, which the hydro
// module's exceptions then carry. Bad options are found before a run starts.
#include <mpi.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace jamflow::hydro {

/// Thrown when a PETSc call fails (message names the call and PETSc's error text).
class PetscCallError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Replaces PETSc's error handler by one that records the innermost message of each error
/// (see take_petsc_error_message); with `print_trace` (`jamflow run --verbose`) PETSc's
/// traceback is printed as well. Call once, after PetscInitialize.
void record_petsc_errors(bool print_trace);

/// The innermost message of the last PETSc error since the last call, and forgets it; ""
/// when none was recorded (or record_petsc_errors was not called).
std::string take_petsc_error_message();

/// Where options came from, for messages: "solver.petsc_options" or "after --", and the
/// tokens as given ("-ksp_type", "cg", ...).
struct PetscOptionSource {
  std::string name;
  std::vector<std::string> tokens;
};

/// Collective. Sets up a matrix, KSP and PC of the engine's default types with `prefix` from
/// the options database, as the solver will, so that an unknown type or a value that is not
/// a number is refused before the run writes anything. Throws jamflow::InputError, one line
/// naming the option PETSc refused (and its source) and PETSc's message. Options read only
/// when a solve starts (sub-solver options such as -sub_pc_type) are not covered; a bad
/// one there fails the run (exit 3) with PETSc's message in the same one-line form.
void check_petsc_options(MPI_Comm comm, const std::string& prefix, const std::vector<PetscOptionSource>& sources);

/// Inserts the tokens into PETSc's options database (nothing for none); throws
/// jamflow::InputError naming the source if PETSc cannot parse them.
void insert_petsc_options(const PetscOptionSource& source);

}  // namespace jamflow::hydro
