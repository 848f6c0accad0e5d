// Galerkin-projected initial guesses (include/jamflow/hydro/solution_history.hpp, docs/solver.md).
#include "jamflow/hydro/solution_history.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "petsc_check.hpp"

namespace jamflow::hydro {
namespace {

// Local parts of the dot products x_i . y for the first `count` vectors, appended to `out`
// (summed over ranks by the caller with one reduction).
void local_dots(const std::vector<Vec>& xs, std::size_t count, Vec y, std::vector<double>& out) {
  PetscInt n = 0;
  const PetscScalar* ya = nullptr;
  JF_PETSC(VecGetLocalSize(y, &n));
  JF_PETSC(VecGetArrayRead(y, &ya));
  for (std::size_t i = 0; i < count; ++i) {
    Vec x = xs[i];
    const PetscScalar* xa = nullptr;
    JF_PETSC(VecGetArrayRead(x, &xa));
    double s = 0.0;
    for (PetscInt k = 0; k < n; ++k) s += xa[k] * ya[k];
    JF_PETSC(VecRestoreArrayRead(x, &xa));
    out.push_back(s);
  }
  JF_PETSC(VecRestoreArrayRead(y, &ya));
}

}  // namespace

std::vector<double> solve_semidefinite(std::vector<double> G, std::vector<double> r, double rel_tol) {
  const std::size_t m = r.size();
  if (G.size() != m * m) throw std::invalid_argument("solve_semidefinite: G must be m x m");
  std::vector<double> c(m, 0.0);
  if (m == 0) return c;
  double max_diag = 0.0;
  for (std::size_t i = 0; i < m; ++i) max_diag = std::max(max_diag, G[i * m + i]);
  if (!(max_diag > 0.0)) return c;
  // Pivoted Cholesky G(p, p) = L L^T, stopping at the first pivot below rel_tol * max_diag.
  std::vector<std::size_t> p(m);
  std::iota(p.begin(), p.end(), 0);
  std::vector<double> L(m * m, 0.0);  // L[k * m + j]: row k of L in pivoted order
  std::size_t rank = 0;
  std::vector<double> d(m);
  for (std::size_t i = 0; i < m; ++i) d[i] = G[i * m + i];
  for (; rank < m; ++rank) {
    std::size_t best = rank;
    for (std::size_t k = rank + 1; k < m; ++k)
      if (d[p[k]] > d[p[best]]) best = k;
    if (!(d[p[best]] > rel_tol * max_diag)) break;
    std::swap(p[rank], p[best]);
    std::swap_ranges(L.begin() + static_cast<std::ptrdiff_t>(rank * m),
                     L.begin() + static_cast<std::ptrdiff_t>(rank * m + rank),
                     L.begin() + static_cast<std::ptrdiff_t>(best * m));
    const double piv = std::sqrt(d[p[rank]]);
    L[rank * m + rank] = piv;
    for (std::size_t k = rank + 1; k < m; ++k) {
      double s = G[p[k] * m + p[rank]];
      for (std::size_t j = 0; j < rank; ++j) s -= L[k * m + j] * L[rank * m + j];
      L[k * m + rank] = s / piv;
      d[p[k]] -= L[k * m + rank] * L[k * m + rank];
    }
  }
  // Forward and back substitution on the kept directions p[0..rank).
  std::vector<double> y(rank);
  for (std::size_t k = 0; k < rank; ++k) {
    double s = r[p[k]];
    for (std::size_t j = 0; j < k; ++j) s -= L[k * m + j] * y[j];
    y[k] = s / L[k * m + k];
  }
  for (std::size_t k = rank; k-- > 0;) {
    double s = y[k];
    for (std::size_t j = k + 1; j < rank; ++j) s -= L[j * m + k] * c[p[j]];
    c[p[k]] = s / L[k * m + k];
  }
  return c;
}

SolutionHistory::~SolutionHistory() { clear_noexcept(); }

void SolutionHistory::destroy_all(bool check) {
  for (auto& [slot, entries] : slots_)
    for (auto& e : entries)
      for (Vec* v : {&e.x, &e.Rx}) {
        const PetscErrorCode ierr = VecDestroy(v);
        if (check) JF_PETSC(ierr);
      }
  slots_.clear();
}

void SolutionHistory::clear_noexcept() noexcept {
  // PETSc error codes are ignored: this runs in destructors.
  try {
    destroy_all(false);
  } catch (...) {
  }
}

void SolutionHistory::set_depth(int depth) {
  if (depth < 1) throw std::invalid_argument("SolutionHistory: depth must be >= 1");
  clear();
  depth_ = depth;
}

void SolutionHistory::clear() { destroy_all(true); }

bool SolutionHistory::form_guess(Mat R, int slot, Vec b, Vec x) {
  auto it = slots_.find(slot);
  if (it == slots_.end() || it->second.empty()) {
    JF_PETSC(VecZeroEntries(x));
    return false;
  }
  auto& entries = it->second;
  if (entries.size() == 1 && depth_ == 1) {
    JF_PETSC(VecCopy(entries.front().x, x));
    return true;
  }
  std::vector<Vec> xs;
  for (auto& e : entries) {
    if (e.version != matrix_version_) {
      if (e.Rx == nullptr) JF_PETSC(VecDuplicate(e.x, &e.Rx));
      JF_PETSC(MatMult(R, e.x, e.Rx));
      e.version = matrix_version_;
    }
    xs.push_back(e.x);
  }
  // One reduction: the upper triangle of G = X^T R X (row by row) and X^T b.
  const std::size_t m = xs.size();
  std::vector<double> dots;
  dots.reserve(m * (m + 1) / 2 + m);
  for (std::size_t j = 0; j < m; ++j) local_dots(xs, j + 1, entries[j].Rx, dots);  // x_i . R x_j, i <= j
  local_dots(xs, m, b, dots);
  MPI_Comm comm = MPI_COMM_NULL;
  JF_PETSC(PetscObjectGetComm(reinterpret_cast<PetscObject>(x), &comm));
  std::vector<double> sums(dots.size());
  MPI_Allreduce(dots.data(), sums.data(), static_cast<int>(dots.size()), MPI_DOUBLE, MPI_SUM, comm);
  std::vector<double> G(m * m), r(m);
  std::size_t k = 0;
  for (std::size_t j = 0; j < m; ++j)
    for (std::size_t i = 0; i <= j; ++i, ++k) G[i * m + j] = G[j * m + i] = sums[k];
  for (std::size_t i = 0; i < m; ++i) r[i] = sums[k + i];
  const std::vector<double> c = solve_semidefinite(G, r);
  JF_PETSC(VecZeroEntries(x));
  JF_PETSC(VecMAXPY(x, static_cast<PetscInt>(m), c.data(), xs.data()));
  return true;
}

void SolutionHistory::record(int slot, Vec x) {
  auto& entries = slots_[slot];
  Entry e;
  if (static_cast<int>(entries.size()) >= depth_) {  // recycle the oldest vectors
    e = entries.front();
    entries.erase(entries.begin());
  } else {
    JF_PETSC(VecDuplicate(x, &e.x));
  }
  JF_PETSC(VecCopy(x, e.x));
  e.version = -1;
  entries.push_back(e);
}

}  // namespace jamflow::hydro
