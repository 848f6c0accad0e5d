#pragma once
// Test-only fault injection (docs/testing.md, "Fault injection"): the environment variable
//
//   JAMFLOW_INJECT_FAULT=STAGE:RANK:WHEN[:ACTION]
//
// makes rank RANK fail in stage STAGE (pairs, assembly, solve, output, checkpoint), the first
// time that stage is reached at step >= WHEN (WHEN = #N: the N-th time the stage is reached
// on that rank). ACTION:
//   throw  (default) throw at the end of the stage's local work: the ranks agree and stop;
//   early  throw at the start of the stage, before its collective calls: the other ranks wait
//          in them and the failing rank stops all after the agreement timeout (MPI_Abort);
//   kill@K SIGKILL this process at the K-th HDF5 write call of the stage's file (output:
//          snapshot; checkpoint: checkpoint.h5), as a kill -9 or a power cut in mid-write.
//   nan    (assembly, solve) make one value of this rank's result NaN: the force on its first
//          owned particle (assembly), its velocity (solve); the stage's finiteness check must
//          find it, as a NaN from a bug or a blow-up on one rank.
//   fill@K (output, checkpoint) at the K-th HDF5 write call of the stage's file, fill the
//          filesystem of the run's folder (a file 'test_disk_filler' there, written until the
//          kernel answers ENOSPC), as another program filling the disk in mid-write; refused
//          on a filesystem larger than 64 MiB (tests mount a small tmpfs for it).
// Unset: no injection at all. Read once, when the run starts; nothing else reads it.
//
//   JAMFLOW_TEST_FILE_SIZE_LIMIT=BYTES
//
// sets RLIMIT_FSIZE of every rank to BYTES (and ignores SIGXFSZ, so that a write beyond it
// fails with EFBIG, as on a full disk) once MPI is running: a limit set before mpiexec would
// stop MPI's own start-up files.
#include <functional>
#include <optional>
#include <string>

#include "jamflow/parallel/failure_agreement.hpp"

namespace jamflow::simulation {

/// Applies JAMFLOW_TEST_FILE_SIZE_LIMIT if set (std::invalid_argument if malformed).
void apply_test_file_size_limit();

class FaultInjector {
 public:
  /// The fault named by JAMFLOW_INJECT_FAULT for this rank, if any (std::invalid_argument
  /// for a malformed value).
  static std::optional<FaultInjector> from_environment(int rank, const std::string& out_dir);
  static FaultInjector parse(const std::string& spec, int rank, const std::string& out_dir = ".");

  void set_step(long long step) { step_ = step; }
  /// Called by the failure agreement at the start and at the end of each stage.
  void at(parallel::Stage s, bool at_start);
  /// For the HDF5 writer of the current stage s: a hook called before each write call that
  /// kills this process at the K-th one; empty unless a kill fault is due now.
  std::function<void()> write_hook(parallel::Stage s);
  /// For a stage that can corrupt its result (FailureAgreement::inject_nan): true once, when
  /// a nan fault is due now in stage s.
  bool nan_due(parallel::Stage s);

 private:
  enum class Action { none, throw_late, throw_early, kill, nan, fill };
  std::string spec_;
  std::string out_dir_;  ///< the run's folder (fill@K fills its filesystem)
  parallel::Stage stage_ = parallel::Stage::step;
  bool mine_ = false;           ///< the fault is for this rank
  bool by_occurrence_ = false;  ///< WHEN = #N
  long long when_ = 0;
  Action action_ = Action::none;
  int kill_at_ = 0;  ///< K of kill@K or fill@K
  long long step_ = 0;
  long long occurrences_ = 0;
  bool due_ = false;    ///< the current occurrence of stage_ is the one
  bool fired_ = false;  ///< once only
};

}  // namespace jamflow::simulation
