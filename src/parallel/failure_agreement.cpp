#include "jamflow/parallel/failure_agreement.hpp"

#include <time.h>

#include <cstdio>
#include <vector>

namespace jamflow::parallel {

const char* to_string(Stage s) {
  switch (s) {
    case Stage::pairs: return "pairs";
    case Stage::assembly: return "assembly";
    case Stage::solve: return "solve";
    case Stage::output: return "output";
    case Stage::checkpoint: return "checkpoint";
    case Stage::step: return "step";
  }
  return "unknown";
}

FailureAgreement::FailureAgreement(MPI_Comm comm, std::string prefix, double timeout_seconds)
    : prefix_(std::move(prefix)), timeout_(timeout_seconds) {
  MPI_Comm_dup(comm, &comm_);
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

FailureAgreement::~FailureAgreement() {
  if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
}

std::string FailureAgreement::message(int rank, Stage s, const std::string& why) const {
  // Every rank failing alike (reduced data: an overlap blow-up, a diverged solve) names no rank.
  char where[128];
  if (rank < 0)
    std::snprintf(where, sizeof where, "failed at strain %.6g, step %lld", strain_, step_);
  else
    std::snprintf(where, sizeof where, "rank %d failed at strain %.6g, step %lld (%s)", rank, strain_, step_,
                  to_string(s));
  return prefix_ + ": " + where + ": " + why;
}

void FailureAgreement::abort_alone(Stage s, const std::string& why) const {
  char waited[160];
  std::snprintf(waited, sizeof waited, " (the other ranks did not reach the agreement within %g s: stopping all ranks)",
                timeout_);
  const std::string line = message(rank_, s, why) + waited;
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
  if (last_words_) {
    try {
      last_words_(line, s);
    } catch (...) {
      // The diagnosis is on stderr already.
    }
  }
  MPI_Abort(MPI_COMM_WORLD, 3);
  std::_Exit(3);  // not reached: MPI_Abort does not return
}

void FailureAgreement::agree(Stage s, const std::string& local_error) const {
  const bool failed = !local_error.empty();
  if (size_ == 1) {
    if (failed) throw AgreedFailure(-1, s, local_error);
    return;
  }
  // One reduction (MPI_MIN) of {this rank if failed, else size; -1 if healthy, else 0}: the
  // lowest failing rank (size: none) and whether any rank is healthy (-1) or none (0).
  const int mine[2] = {failed ? rank_ : size_, failed ? 0 : -1};
  int agreed[2] = {size_, -1};
  MPI_Request req;
  MPI_Iallreduce(mine, agreed, 2, MPI_INT, MPI_MIN, comm_, &req);
  if (!failed) {
    MPI_Wait(&req, MPI_STATUS_IGNORE);
  } else {
    // A failing rank waits only so long: the others may be blocked in a collective call of
    // the stage that this rank never reached.
    const double deadline = MPI_Wtime() + timeout_;
    int done = 0;
    while (true) {
      MPI_Test(&req, &done, MPI_STATUS_IGNORE);
      if (done) break;
      if (MPI_Wtime() > deadline) abort_alone(s, local_error);
      const timespec pause{0, 200000};  // 0.2 ms: do not spin a core the others need
      nanosleep(&pause, nullptr);
    }
  }
  const int lowest = agreed[0];
  const bool every_rank = agreed[1] == 0;
  if (lowest == size_) return;
  // The lowest failing rank's stage and message, to every rank. (A rank that failed early in
  // a stage skips the agreements inside it, so its agreement may meet another stage's on the
  // healthy ranks: all are alike, so they match, and the failing rank's stage is the one named.)
  int head[2] = {static_cast<int>(s), static_cast<int>(local_error.size())};
  MPI_Bcast(head, 2, MPI_INT, lowest, comm_);
  std::string why = rank_ == lowest ? local_error : std::string(static_cast<std::size_t>(head[1]), '\0');
  MPI_Bcast(why.data(), head[1], MPI_CHAR, lowest, comm_);
  throw AgreedFailure(every_rank ? -1 : lowest, static_cast<Stage>(head[0]), why);
}

}  // namespace jamflow::parallel
