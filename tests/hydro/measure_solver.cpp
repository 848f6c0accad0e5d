// Measurement program for docs/solver.md: preconditioner candidates and the two-right-hand-side
// strategies on the N = 2000 test matrix of toolchain.md section 5 (random particles in a periodic
// unit cube, about 12.7 neighbours each, in cell order; each rank owns a contiguous range).
// Usage: mpiexec -n P hydro_measure_solver [N] [repetitions] [drag] [n_stiff]
#include <mpi.h>
#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "support/reference_solver_options.hpp"
#include "synthetic_system.hpp"

using jamflow::hydro::MultiRhsMethod;
using jamflow::hydro::ResistanceSystem;
namespace testing = jamflow::hydro::testing;
using jamflow::hydro::testing::Lcg;
using jamflow::hydro::testing::SyntheticSystem;

namespace {

// Toolchain.md section 5: cutoff chosen for 12.7 neighbours on average at unit number density N.
SyntheticSystem cube_system(PetscInt n, double drag, int n_stiff, std::uint64_t seed) {
  Lcg rng(seed);
  const double cutoff = std::cbrt(12.7 * 3.0 / (4.0 * M_PI * static_cast<double>(n)));
  const int cells = std::max(1, static_cast<int>(1.0 / cutoff));
  std::vector<std::array<double, 3>> x(static_cast<std::size_t>(n));
  for (auto& p : x)
    for (auto& c : p) c = rng.uniform();
  auto cell_of = [&](const std::array<double, 3>& p) {
    int ix = std::min(cells - 1, int(p[0] * cells)), iy = std::min(cells - 1, int(p[1] * cells)),
        iz = std::min(cells - 1, int(p[2] * cells));
    return (ix * cells + iy) * cells + iz;
  };
  std::sort(x.begin(), x.end(), [&](const auto& a, const auto& b) { return cell_of(a) < cell_of(b); });
  struct Candidate {
    PetscInt i, j;
    double r;
    std::array<double, 3> e;
  };
  std::vector<Candidate> found;
  for (PetscInt i = 0; i < n; ++i)
    for (PetscInt j = i + 1; j < n; ++j) {
      std::array<double, 3> d{};
      double r2 = 0;
      for (int c = 0; c < 3; ++c) {
        d[c] = x[j][c] - x[i][c];
        d[c] -= std::round(d[c]);  // periodic minimum image
        r2 += d[c] * d[c];
      }
      if (r2 < cutoff * cutoff) {
        const double r = std::sqrt(r2);
        found.push_back({i, j, r, {d[0] / r, d[1] / r, d[2] / r}});
      }
    }
  std::vector<std::size_t> by_distance(found.size());
  for (std::size_t k = 0; k < found.size(); ++k) by_distance[k] = k;
  std::sort(by_distance.begin(), by_distance.end(), [&](auto a, auto b) { return found[a].r < found[b].r; });
  std::vector<double> factor(found.size(), 1.0);
  for (int k = 0; k < n_stiff && k < int(found.size()); ++k) factor[by_distance[k]] = 1000.0;
  SyntheticSystem sys;
  sys.n_particles = n;
  sys.drag = drag;
  for (std::size_t k = 0; k < found.size(); ++k) {
    const double s = (1.0 + rng.uniform()) * factor[k];
    sys.pairs.push_back({found[k].i, found[k].j, testing::pair_block(found[k].e, s)});
  }
  return sys;
}

// Small change of every pair coefficient, as between two time steps.
SyntheticSystem perturbed(const SyntheticSystem& base, int step) {
  SyntheticSystem s = base;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const double f = 1.0 + 1e-3 * std::sin(0.37 * double(k) + step);
    for (auto& v : s.pairs[k].k) v *= f;
  }
  return s;
}

std::vector<double> rhs(PetscInt lo, PetscInt hi, double phase, int step) {
  std::vector<double> b;
  for (PetscInt i = 6 * lo; i < 6 * hi; ++i)
    b.push_back(std::cos(0.37 * i + phase) * (1.0 + 1e-3 * std::sin(0.1 * i + step)));
  return b;
}

struct Timing {
  double best = 1e300, sum = 0;
  int count = 0;
  void add(double t) {
    best = std::min(best, t);
    sum += t;
    ++count;
  }
  double mean() const { return count ? sum / count : 0; }
};

}  // namespace

int main(int argc, char** argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  {
    const PetscInt n = argc > 1 ? std::atoi(argv[1]) : 2000;
    const int reps = argc > 2 ? std::atoi(argv[2]) : 5;
    const double drag = argc > 3 ? std::atof(argv[3]) : 1.0;
    const int n_stiff = argc > 4 ? std::atoi(argv[4]) : 0;
    int rank = 0, size = 1;
    MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
    MPI_Comm_size(PETSC_COMM_WORLD, &size);
    const auto base = cube_system(n, drag, n_stiff, 12345);
    auto [lo, hi] = testing::owned_range(n, rank, size);
    if (rank == 0)
      std::printf("# N=%d pairs=%zu ranks=%d drag=%g stiff=%d reps=%d\n", int(n), base.pairs.size(), size, drag,
                  n_stiff, reps);

    // 1. Preconditioner candidates: a new assembly before every solve (as in time stepping), so
    //    the solve time includes the PC setup / factorisation. Cold start (zero guess).
    struct Config {
      const char* name;
      const char* options;
      bool serial_only;
    };
    const Config configs[] = {
        {"bjacobi+icc(0), baij (default)", "", false},
        {"pbjacobi, baij", "-pc_type pbjacobi", false},
        {"none, baij", "-pc_type none", false},
        {"bjacobi+icc(0), aij", "-mat_type aij", false},
        {"gamg, aij", "-mat_type aij -pc_type gamg", false},
        {"cholesky mumps, aij", "-mat_type aij -pc_type cholesky -pc_factor_mat_solver_type mumps", false},
        {"cholesky cholmod, aij", "-mat_type aij -pc_type cholesky -pc_factor_mat_solver_type cholmod", true},
    };
    if (rank == 0)
      std::printf(
          "| PC (matrix) | its | assembly ms (wall) | setup+solve ms (cpu) | setup+solve ms (wall) "
          "|\n|---|---|---|---|---|\n");
    int index = 0;
    for (const auto& cfg : configs) {
      if (cfg.serial_only && size > 1) continue;
      const std::string prefix = "m" + std::to_string(index++) + "_";
      std::string opts;
      std::string o = cfg.options;
      for (std::size_t pos = 0; (pos = o.find('-', pos)) != std::string::npos; ++pos)
        if (pos == 0 || o[pos - 1] == ' ') {
          o.insert(pos + 1, prefix);
          pos += prefix.size();
        }
      PetscOptionsInsertString(nullptr, o.c_str());
      ResistanceSystem rs(PETSC_COMM_WORLD, prefix, jamflow::testing_support::reference_solver_options());
      Timing assembly, solve, wall;
      PetscInt its = 0;
      for (int step = 0; step < reps + 1; ++step) {
        const auto sys = perturbed(base, step);
        MPI_Barrier(PETSC_COMM_WORLD);
        double t0 = MPI_Wtime();
        testing::assemble(rs, sys, PETSC_COMM_WORLD, step == 0);
        double t_asm = MPI_Wtime() - t0;
        auto b = rhs(lo, hi, 0.0, step);
        std::vector<double> x(b.size());
        rs.solver().clear_warm_starts();
        // CPU time (toolchain.md: on the loaded machine CPU time is the quiet-machine figure).
        // The solve includes the numeric PC setup / refactorisation after the new assembly.
        std::clock_t c1 = std::clock();
        auto st = rs.solve(b.data(), x.data(), 0);
        std::clock_t c2 = std::clock();
        if (step > 0) {  // step 0 includes the symbolic setup
          assembly.add(t_asm);
          solve.add(double(c2 - c1) / CLOCKS_PER_SEC);
          wall.add(st.seconds);
        }
        its = st.iterations;
      }
      if (rank == 0)
        std::printf("| %s | %d | %.2f | %.2f | %.2f |\n", cfg.name, int(its), 1e3 * assembly.best, 1e3 * solve.best,
                    1e3 * wall.best);
    }

    // 2. Two right-hand sides (slot 0 rate-proportional, slot 1 rate-independent), default PC.
    if (rank == 0)
      std::printf(
          "\n| two-rhs method | start | its (rhs0, rhs1) | both, cpu min | both, cpu mean | both, wall min "
          "|\n|---|---|---|---|---|---|\n");
    for (bool warm : {false, true}) {
      for (auto method : {MultiRhsMethod::kSequentialSolves, MultiRhsMethod::kKspMatSolve}) {
        ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
        Timing both, both_cpu;
        PetscInt its0 = 0, its1 = 0;
        for (int step = 0; step < reps + 1; ++step) {
          testing::assemble(rs, perturbed(base, step), PETSC_COMM_WORLD, step == 0);
          auto b0 = rhs(lo, hi, 0.0, step), b1 = rhs(lo, hi, 1.3, step);
          std::vector<double> x0(b0.size()), x1(b1.size());
          if (!warm) rs.solver().clear_warm_starts();
          MPI_Barrier(PETSC_COMM_WORLD);
          const double t0 = MPI_Wtime();
          const std::clock_t c0 = std::clock();
          auto st = rs.solve_many({b0.data(), b1.data()}, {x0.data(), x1.data()}, {0, 1}, method);
          const double t = MPI_Wtime() - t0;
          const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
          if (step > 0) {
            both.add(t);
            both_cpu.add(cpu);
          }
          its0 = st[0].iterations;
          its1 = st[1].iterations;
        }
        if (rank == 0)
          std::printf("| %s | %s | %d, %d | %.2f ms | %.2f ms | %.2f ms |\n",
                      method == MultiRhsMethod::kKspMatSolve ? "KSPMatSolve (MATDENSE)" : "two KSPSolve",
                      warm ? "warm" : "cold", int(its0), int(its1), 1e3 * both_cpu.best, 1e3 * both_cpu.mean(),
                      1e3 * both.best);
      }
    }
  }
  PetscCall(PetscFinalize());
  return 0;
}
