// PETSc errors as one-line messages (petsc_errors.hpp).
#include "jamflow/hydro/petsc_errors.hpp"

#include <petscksp.h>

#include <cctype>
#include <string>
#include <utility>

#include "jamflow/input_error.hpp"

namespace jamflow::hydro {
namespace {

// PETSc calls its handler once where an error is detected (PETSC_ERROR_INITIAL, with the
// message) and again at every level it passes on the way out (PETSC_ERROR_REPEAT): only
// the first call carries the reason worth reporting.
std::string g_message;
bool g_print_trace = false;

PetscErrorCode record(MPI_Comm comm, int line, const char* function, const char* file, PetscErrorCode code,
                      PetscErrorType type, const char* message, void* context) {
  if (type == PETSC_ERROR_INITIAL) g_message = message != nullptr ? message : "";
  if (g_print_trace) return PetscTraceBackErrorHandler(comm, line, function, file, code, type, message, context);
  return code;
}

/// A matrix, KSP and PC of the engine's types (BlockMatrix: BAIJ; MobilitySolver: CG; block
/// Jacobi, the block_icc kind), each set from the options database, so that the options land
/// where they will.
PetscErrorCode configure_like_the_engine(MPI_Comm comm, const char* prefix, Mat* mat, KSP* ksp) {
  PetscFunctionBeginUser;
  PetscCall(MatCreate(comm, mat));
  PetscCall(MatSetSizes(*mat, 6, 6, PETSC_DETERMINE, PETSC_DETERMINE));
  PetscCall(MatSetBlockSize(*mat, 6));
  PetscCall(MatSetType(*mat, MATBAIJ));
  if (prefix != nullptr) PetscCall(MatSetOptionsPrefix(*mat, prefix));
  PetscCall(MatSetFromOptions(*mat));
  PetscCall(KSPCreate(comm, ksp));
  if (prefix != nullptr) PetscCall(KSPSetOptionsPrefix(*ksp, prefix));
  PetscCall(KSPSetType(*ksp, KSPCG));
  PC pc = nullptr;
  PetscCall(KSPGetPC(*ksp, &pc));
  PetscCall(PCSetType(pc, PCBJACOBI));
  PetscCall(KSPSetFromOptions(*ksp));
  PetscFunctionReturn(0);
}

/// True if `word` occurs in `text` with no letter, digit or '_' on either side.
bool contains_word(const std::string& text, const std::string& word) {
  auto is_word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (std::size_t at = text.find(word); !word.empty() && at != std::string::npos; at = text.find(word, at + 1)) {
    const bool left = at == 0 || !is_word(text[at - 1]);
    const bool right = at + word.size() == text.size() || !is_word(text[at + word.size()]);
    if (left && right) return true;
  }
  return false;
}

/// "-name value" pairs (value "" for a flag): a token that does not start with '-', or is a
/// negative number, is the value of the option before it.
std::vector<std::pair<std::string, std::string>> option_pairs(const std::vector<std::string>& tokens) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& t : tokens) {
    const bool value = !out.empty() && out.back().second.empty() &&
                       (t.empty() || t[0] != '-' ||
                        (t.size() > 1 && (std::isdigit(static_cast<unsigned char>(t[1])) || t[1] == '.')));
    if (value)
      out.back().second = t;
    else
      out.emplace_back(t, "");
  }
  return out;
}

/// The option PETSc's message is about: the first whose value, else whose name, it
/// mentions; all of them when it mentions none.
std::string blame(const std::string& message, const std::vector<PetscOptionSource>& sources) {
  for (bool by_value : {true, false})
    for (const auto& s : sources)
      for (const auto& [name, value] : option_pairs(s.tokens)) {
        const std::string key = by_value ? value : name.substr(name.find_first_not_of('-'));
        if (contains_word(message, key))
          return "PETSc option '" + name + (value.empty() ? "" : " " + value) + "' (" + s.name + ")";
      }
  std::string all;
  for (const auto& s : sources) {
    for (const auto& t : s.tokens) all += (all.empty() ? "" : " ") + t;
  }
  return "PETSc options '" + all + "'";
}

}  // namespace

void record_petsc_errors(bool print_trace) {
  g_print_trace = print_trace;
  PetscPushErrorHandler(record, nullptr);
}

std::string take_petsc_error_message() {
  std::string message = std::exchange(g_message, std::string());
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';  // jamflow's messages are one line
  return message;
}

void check_petsc_options(MPI_Comm comm, const std::string& prefix, const std::vector<PetscOptionSource>& sources) {
  // Recorded here whatever the global handler is: the message names the option.
  PetscPushErrorHandler(record, nullptr);
  Mat mat = nullptr;
  KSP ksp = nullptr;
  const PetscErrorCode code = configure_like_the_engine(comm, prefix.empty() ? nullptr : prefix.c_str(), &mat, &ksp);
  PetscPopErrorHandler();
  KSPDestroy(&ksp);
  MatDestroy(&mat);
  const std::string message = take_petsc_error_message();
  if (code != 0) throw InputError("jamflow run: " + blame(message, sources) + ": " + message);
}

void insert_petsc_options(const PetscOptionSource& source) {
  std::string joined;
  for (const auto& t : source.tokens) joined += t + " ";
  if (joined.empty()) return;
  PetscPushErrorHandler(record, nullptr);
  const PetscErrorCode code = PetscOptionsInsertString(nullptr, joined.c_str());
  PetscPopErrorHandler();
  const std::string message = take_petsc_error_message();
  if (code != 0)
    throw InputError("jamflow run: " + source.name + ": PETSc cannot read '" + joined.substr(0, joined.size() - 1) +
                     "': " + message);
}

}  // namespace jamflow::hydro
