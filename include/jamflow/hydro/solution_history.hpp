#pragma once
// Initial guesses for repeated solves R x = b whose matrix and right-hand side change a little
// between calls (the velocity solves of every integrator stage, docs/solver.md "initial guess").
//
// Each right-hand-side family ("slot": the rate-proportional and the rate-independent part)
// keeps its last `depth` solutions x_1..x_m. The guess for a new system R x = b is the Galerkin
// projection onto their span: x0 = sum_i c_i x_i with (X^T R X) c = X^T b, i.e. the vector of
// the span closest to the solution in the energy norm (R is SPD). It is never worse than the
// previous solution alone, or than zero, in that norm. depth 1 is the plain warm start (the
// previous solution, no extra work); depth m > 1 costs m matrix-vector products per new
// matrix and one reduction per solve.
//
// Why more than one vector: stiff contact springs make the forces of the predictor and the
// corrector stages alternate (the corrector's contact force can point away from the
// predictor's), so the last solution is a poor guess and the one of the same stage a step
// earlier is a good one; the projection picks the right combination without knowing stages.
#include <map>
#include <vector>

#include <petscmat.h>

namespace jamflow::hydro {

class SolutionHistory {
 public:
  explicit SolutionHistory(int depth = 1) : depth_(depth) {}
  ~SolutionHistory();
  SolutionHistory(const SolutionHistory&) = delete;
  SolutionHistory& operator=(const SolutionHistory&) = delete;

  void set_depth(int depth);  // >= 1; clears the history
  int depth() const { return depth_; }
  void clear();                                 // the numbering changed: old solutions mean nothing
  void clear_noexcept() noexcept;               // for destructors
  void matrix_changed() { ++matrix_version_; }  // stored products R x_i are stale

  // Writes the guess for slot `slot` into x (collective). Returns false, with x zeroed, when
  // the slot has no history yet.
  bool form_guess(Mat R, int slot, Vec b, Vec x);
  // Remembers x as the newest solution of `slot` (a copy; the oldest is dropped beyond depth).
  void record(int slot, Vec x);

 private:
  struct Entry {
    Vec x = nullptr;
    Vec Rx = nullptr;  // R x for the matrix version `version`
    long version = -1;
  };
  void destroy_all(bool check);  // check: throw on a PETSc error
  int depth_;
  long matrix_version_ = 0;
  std::map<int, std::vector<Entry>> slots_;  // newest last
};

// Solves the small symmetric positive semi-definite system G c = r (G row-major, m x m) by
// Cholesky with diagonal pivoting; directions whose pivot falls below rel_tol times the largest
// diagonal entry are dropped (c_i = 0), so nearly parallel history vectors cannot blow up the
// coefficients. Deterministic.
std::vector<double> solve_semidefinite(std::vector<double> G, std::vector<double> r, double rel_tol = 1e-12);

}  // namespace jamflow::hydro
