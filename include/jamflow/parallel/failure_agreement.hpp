#pragma once
// "Any rank failed, all ranks stop" (docs/architecture.md, "Failure protocol"). A failure on
// one rank (an exception in its local work, an I/O error of the rank that writes) would leave
// the others waiting in the next collective call. Instead the ranks agree at the end of each
// stage of a step (pair evaluation, assembly, solve, output, checkpoint): every rank runs the
// stage, catches what it throws, and all take part in one small reduction of a status flag;
// if any rank failed, every rank throws the same AgreedFailure, naming the lowest failing rank
// and its message, and the run ends cleanly on all of them (exit 3, last checkpoint kept). This
// is the error->all / error->one distinction of LAMMPS made collective, like PETSc's collective
// error checks.
//
// What a stage agreement cannot cover is a rank that fails *before* a collective call inside
// the stage that the others have entered: they wait there and never reach the agreement. The
// failing rank therefore waits for the agreement only `timeout` seconds; then it prints the
// one-line diagnosis itself (naming itself and the stage), runs the caller's last words
// (failure.json) and ends every rank with MPI_Abort(3). No checkpoint is written by then, so
// the last good one stays.
#include <mpi.h>

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace jamflow::parallel {

/// Where in a step a failure happened. `step` is the whole step (anything not in a finer stage).
enum class Stage { pairs, assembly, solve, output, checkpoint, step };
const char* to_string(Stage s);

/// Thrown on every rank once the ranks agreed that some rank failed.
class AgreedFailure : public std::runtime_error {
 public:
  /// rank: the lowest failing rank, or -1 when every rank failed alike (reduced data).
  AgreedFailure(int rank, Stage stage, const std::string& why) : std::runtime_error(why), rank_(rank), stage_(stage) {}
  int rank() const { return rank_; }
  Stage stage() const { return stage_; }

 private:
  int rank_;
  Stage stage_;
};

class FailureAgreement {
 public:
  /// Collective (duplicates comm, so that an agreement never matches another collective).
  /// `prefix` starts every message ("jamflow run"); `timeout` in seconds (see above).
  FailureAgreement(MPI_Comm comm, std::string prefix, double timeout_seconds = 10.0);
  ~FailureAgreement();
  FailureAgreement(const FailureAgreement&) = delete;
  FailureAgreement& operator=(const FailureAgreement&) = delete;

  /// Where the run is, for the messages (call once per step).
  void set_position(long long step, double strain) {
    step_ = step;
    strain_ = strain;
  }
  /// Test-only fault injection (src/simulation/fault_injection.hpp): called at the start
  /// (at_start) and at the end of every stage on this rank; it throws to simulate a failure
  /// of this rank there (at the start: before the stage's collective calls).
  void set_injector(std::function<void(Stage, bool at_start)> injector) { injector_ = std::move(injector); }
  /// Test-only, as set_injector: asked by a stage that can corrupt its own result (assembly:
  /// a force, solve: a velocity) whether to make one value of this rank NaN now. The stage's
  /// own finiteness check must then catch it like a real NaN.
  void set_nan_injector(std::function<bool(Stage)> injector) { nan_injector_ = std::move(injector); }
  bool inject_nan(Stage s) const { return nan_injector_ && nan_injector_(s); }
  /// What the failing rank does before MPI_Abort (the run's failure.json).
  void set_last_words(std::function<void(const std::string& line, Stage s)> f) { last_words_ = std::move(f); }

  /// Collective: runs `f` (this rank's part of stage s), then agrees. Returns f's result on
  /// every rank if no rank failed; otherwise throws AgreedFailure on every rank.
  template <class F>
  auto run(Stage s, F&& f) -> decltype(f());

  /// Collective: agree on this rank's error ("" = none); throws AgreedFailure if any rank failed.
  void agree(Stage s, const std::string& local_error) const;

  /// "PREFIX: rank R failed at strain S, step N (STAGE): WHY"; rank < 0 (every rank):
  /// "PREFIX: failed at strain S, step N: WHY".
  std::string message(int rank, Stage s, const std::string& why) const;

 private:
  void inject(Stage s, bool at_start) const {
    if (injector_) injector_(s, at_start);
  }
  [[noreturn]] void abort_alone(Stage s, const std::string& why) const;

  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
  std::string prefix_;
  double timeout_;
  long long step_ = 0;
  double strain_ = 0.0;
  std::function<void(Stage, bool)> injector_;
  std::function<bool(Stage)> nan_injector_;
  std::function<void(const std::string&, Stage)> last_words_;
};

template <class F>
auto FailureAgreement::run(Stage s, F&& f) -> decltype(f()) {
  using R = decltype(f());
  std::string error;
  std::optional<std::conditional_t<std::is_void_v<R>, int, R>> result;
  try {
    inject(s, true);
    if constexpr (std::is_void_v<R>) {
      f();
      result = 0;
    } else {
      result.emplace(f());
    }
    inject(s, false);
  } catch (const AgreedFailure&) {
    throw;  // a finer stage inside f already agreed: every rank throws it
  } catch (const std::exception& e) {
    error = e.what();
    if (error.empty()) error = "unknown error";
  }
  agree(s, error);
  if constexpr (!std::is_void_v<R>) return std::move(*result);
}

/// run() when an agreement is given, else f() alone (the dynamics without a run around it).
template <class F>
auto guarded(FailureAgreement* a, Stage s, F&& f) -> decltype(f()) {
  if (a == nullptr) return f();
  return a->run(s, std::forward<F>(f));
}

}  // namespace jamflow::parallel
