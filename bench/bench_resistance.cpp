// Resistance-solver benchmark: cost and robustness of the preconditioner candidates for
// R_FU u = F on real lubrication matrices (docs/solver.md, results in
// bench/results/resistance_solver/).
//
// For every case (N, phi, drag) it builds the configuration (generate_configuration, fixed
// seed), the Domain (distribute + rebuild), the pair states, the block structure, and then, for
// every candidate preconditioner selected through the PETSc options database (one options prefix
// per candidate), measures
//   - the assembly time (assemble_resistance, minimum over repetitions),
//   - the solve time (PC setup + CG solve after a fresh assembly, zero initial guess, minimum
//     over repetitions), the CG iterations and the true relative residual ||F - R u|| / ||F||.
// The right-hand side is the flow-driven force at unit shear rate plus the repulsion (there are
// no contacts: generated configurations keep every surface gap >= 1e-4).
// A candidate that does not converge within --max-it iterations is reported as
// "failed (reason)"; the benchmark goes on.
//
// Usage: [mpiexec -n P] bench_resistance [options]   (--help lists them)
#include <mpi.h>
#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "benchmark_model.hpp"
#include "jamflow/dynamics/domain.hpp"
#include "jamflow/hydro/assembly.hpp"
#include "jamflow/hydro/resistance_system.hpp"
#include "jamflow/pairs/interaction_model.hpp"
#include "jamflow/pairs/pair_state.hpp"
#include "jamflow/particles/initial_configuration.hpp"

namespace {

using jamflow::Configuration;
using jamflow::LeesEdwards;
using jamflow::ParticleStore;
namespace hydro = jamflow::hydro;
namespace pairs = jamflow::pairs;

// ---------------------------------------------------------------------------------------------
// Command line

struct Settings {
  std::vector<int> sizes{500, 2000, 8000};
  std::vector<double> phis{0.56, 0.60};
  std::vector<std::string> candidates{"icc", "pbjacobi", "gamg", "mumps", "cholmod"};
  bool hard = true;  // hard cases: phi 0.62 (drag 1 and 1e-8), phi 0.56 drag 1e-8
  int hard_size = 2000;
  int reps = 5;
  double solve_budget = 3.0;   // seconds of solves per candidate after which repetitions stop
  int max_direct_size = 8000;  // direct solvers are skipped above this N
  int max_it = 5000;
  double rtol = 1e-8;
  std::uint64_t seed = 1;
  std::string csv;
  std::string machine = "unspecified";
  std::string date = "unspecified";
};

std::vector<std::string> split_csv(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Candidates: the PETSc options that select each preconditioner (docs/solver.md)

struct Candidate {
  std::string key;                                           // command-line name
  std::string label;                                         // table label
  std::vector<std::pair<std::string, std::string>> options;  // without the prefix
  bool direct = false;
  bool serial_only = false;
};

std::vector<Candidate> all_candidates() {
  return {
      {"icc", "bjacobi+icc(0), baij (default)", {}, false, false},
      {"pbjacobi", "pbjacobi, baij", {{"pc_type", "pbjacobi"}}, false, false},
      {"gamg", "gamg, aij", {{"mat_type", "aij"}, {"pc_type", "gamg"}}, false, false},
      {"mumps",
       "cholesky mumps, aij",
       {{"mat_type", "aij"}, {"pc_type", "cholesky"}, {"pc_factor_mat_solver_type", "mumps"}},
       true,
       false},
      {"cholmod",
       "cholesky cholmod, aij",
       {{"mat_type", "aij"}, {"pc_type", "cholesky"}, {"pc_factor_mat_solver_type", "cholmod"}},
       true,
       true},
  };
}

const Candidate& find_candidate(const std::vector<Candidate>& all, const std::string& key) {
  for (const auto& c : all)
    if (c.key == key) return c;
  throw std::invalid_argument("--pcs: unknown preconditioner '" + key +
                              "'; allowed: icc, pbjacobi, gamg, mumps, cholmod");
}

// ---------------------------------------------------------------------------------------------
// One physical case: configuration, domain, pair states, right-hand side

struct CaseSpec {
  int n = 0;
  double phi = 0.0;  // of generate_configuration
  double drag = 1.0;
  std::string tag;               // "main" or the hard-case name
  double compress_to_gap = 0.0;  // > 0: compress affinely until the smallest reduced gap is this
};

struct PreparedCase {
  CaseSpec spec;
  pairs::InteractionModel model;
  std::unique_ptr<LeesEdwards> le;
  std::unique_ptr<jamflow::dynamics::Domain> domain;
  ParticleStore store;
  pairs::ContactBook contacts;
  std::vector<char> in_matrix;
  std::vector<pairs::PairState> pair_states;
  std::vector<std::vector<PetscInt>> structure;
  std::vector<double> rhs;
  // Global counts (each pair counted once, on the rank owning its lower-gid particle).
  long long matrix_pairs = 0, lubricated = 0, close_pairs = 0;
  double min_gap = 0.0;  // smallest reduced gap h of the lubricated pairs
  double seconds_generate = 0.0, seconds_domain = 0.0;
  double phi_actual = 0.0;  // after an affine compression
};

long long global_sum(long long v, MPI_Comm comm) {
  long long s = 0;
  MPI_Allreduce(&v, &s, 1, MPI_LONG_LONG, MPI_SUM, comm);
  return s;
}

double global_max(double v, MPI_Comm comm) {
  double s = 0;
  MPI_Allreduce(&v, &s, 1, MPI_DOUBLE, MPI_MAX, comm);
  return s;
}

double global_min(double v, MPI_Comm comm) {
  double s = 0;
  MPI_Allreduce(&v, &s, 1, MPI_DOUBLE, MPI_MIN, comm);
  return s;
}

void count_pairs(PreparedCase& c, MPI_Comm comm) {
  long long in_m = 0, lub = 0, close = 0;
  double hmin = std::numeric_limits<double>::infinity();
  const auto& list = c.domain->pairs();
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (list[k].i >= c.store.n_owned) continue;  // counted by the owner of the lower gid
    const auto& p = c.pair_states[k];
    in_m += c.in_matrix[k] ? 1 : 0;
    if (!p.lubricated) continue;
    ++lub;
    if (p.h < 0.01) ++close;
    hmin = std::min(hmin, p.h);
  }
  c.matrix_pairs = global_sum(in_m, comm);
  c.lubricated = global_sum(lub, comm);
  c.close_pairs = global_sum(close, comm);
  c.min_gap = global_min(hmin, comm);
}

Configuration generated(const CaseSpec& spec, std::uint64_t seed) {
  jamflow::InitSpec init;
  init.count = static_cast<std::size_t>(spec.n);
  init.volume_fraction = spec.phi;
  init.seed = seed;
  return jamflow::generate_configuration(init);  // deterministic: the same on every rank
}

// Affine compression (positions and box scaled by c, radii kept) that brings the smallest reduced
// gap from h_min to h_target: h + 2 = 2r/(a_i + a_j) scales with r, so h' + 2 = c (h + 2) for every
// pair and the closest pair stays the closest. generate_configuration keeps gaps well above delta
// (its radii are inflated during relaxation), so this is how the benchmark gets many pairs at
// gaps near delta, as in a sheared dense suspension.
Configuration compressed(const Configuration& config, double h_min, double h_target) {
  const double c = (h_target + 2.0) / (h_min + 2.0);
  Configuration out = config;
  out.box.lx *= c;
  out.box.ly *= c;
  out.box.lz *= c;
  for (auto& x : out.position) x = x * c;
  return out;
}

std::unique_ptr<PreparedCase> prepare_case(const CaseSpec& spec, const Configuration& config, MPI_Comm comm) {
  auto c = std::make_unique<PreparedCase>();
  c->spec = spec;
  c->model = jamflow::bench::benchmark_model(spec.drag);
  const double t1 = MPI_Wtime();
  c->phi_actual = config.volume_fraction();
  const double a_max = *std::max_element(config.radius.begin(), config.radius.end());
  const double skin = 0.4;  // scene default neighbour.skin
  const pairs::InteractionModel& model = c->model;
  const jamflow::neighbour::PairRange range = [&model](double ai, double aj) { return model.pair_range(ai, aj); };
  c->le = std::make_unique<LeesEdwards>(config.box, config.strain);
  c->domain = std::make_unique<jamflow::dynamics::Domain>(comm, config.box, model.pair_range(a_max, a_max), skin, 1.2);
  c->domain->distribute(config, c->store);
  c->domain->rebuild(*c->le, c->store, c->contacts, range);
  c->in_matrix = pairs::matrix_pairs(*c->le, c->store, c->domain->pairs(), model, skin);
  c->pair_states = pairs::evaluate_pairs(*c->le, c->store, c->domain->pairs(), c->in_matrix, model);
  c->structure = hydro::block_structure(c->store, c->domain->pairs(), c->in_matrix, c->domain->block_index());

  // Right-hand side: flow-driven forces at unit rate plus repulsion (force balance, method 5.1).
  const pairs::ForceTerms f = pairs::evaluate_forces(c->store, c->pair_states, c->contacts, model);
  c->rhs.resize(f.flow.size());
  for (std::size_t k = 0; k < c->rhs.size(); ++k) c->rhs[k] = f.flow[k] + f.of("repulsion")[k];
  c->seconds_domain = MPI_Wtime() - t1;
  count_pairs(*c, comm);
  return c;
}

// ---------------------------------------------------------------------------------------------
// Measurement of one candidate on one case

struct Measurement {
  std::string status = "ok";  // "ok", "failed (...)", "skipped (...)", "error (...)"
  int reps = 0;
  PetscInt iterations = 0;
  double assembly_ms = 0.0, solve_ms = 0.0, true_residual = 0.0;
};

double true_relative_residual(const hydro::ResistanceSystem& sys, const std::vector<double>& b,
                              const std::vector<double>& x, MPI_Comm comm) {
  std::vector<double> rx(b.size());
  sys.multiply(x.data(), rx.data());
  double local[2] = {0.0, 0.0}, global[2] = {0.0, 0.0};
  for (std::size_t k = 0; k < b.size(); ++k) {
    local[0] += (b[k] - rx[k]) * (b[k] - rx[k]);
    local[1] += b[k] * b[k];
  }
  MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_SUM, comm);
  return global[1] > 0 ? std::sqrt(global[0] / global[1]) : 0.0;
}

// "reason KSP_DIVERGED_ITS (-3) after 5000 iterations" out of the SolverError message.
std::string short_reason(const std::string& what) {
  const auto start = what.find("reason ");
  if (start == std::string::npos) return what.substr(0, 120);
  const auto end = what.find(';', start);
  return what.substr(start + 7, end == std::string::npos ? std::string::npos : end - start - 7);
}

void set_candidate_options(const Candidate& cand, const std::string& prefix) {
  for (const auto& [key, value] : cand.options) {
    const std::string name = "-" + prefix + key;
    PetscErrorCode ierr = PetscOptionsSetValue(nullptr, name.c_str(), value.c_str());
    if (ierr) throw std::runtime_error("PetscOptionsSetValue(" + name + ") failed");
  }
}

template <class F>
double timed_max_over_ranks(MPI_Comm comm, F&& f) {
  MPI_Barrier(comm);
  const double t0 = MPI_Wtime();
  f();
  return global_max(MPI_Wtime() - t0, comm);
}

Measurement measure(PreparedCase& c, const Candidate& cand, const std::string& prefix, const Settings& s,
                    MPI_Comm comm) {
  Measurement m;
  set_candidate_options(cand, prefix);
  auto options = jamflow::bench::block_icc_options(s.rtol);
  options.max_iterations = static_cast<int>(s.max_it);
  hydro::ResistanceSystem sys(comm, prefix, options);
  const auto n_local = static_cast<PetscInt>(c.store.n_owned);
  sys.set_structure(n_local, static_cast<PetscInt>(c.domain->first_block()), c.structure);
  auto assemble = [&] {
    hydro::assemble_resistance(sys, c.store, c.pair_states, c.domain->block_index(), c.model.drag);
  };

  m.assembly_ms = std::numeric_limits<double>::infinity();
  for (int r = 0; r < s.reps; ++r) m.assembly_ms = std::min(m.assembly_ms, 1e3 * timed_max_over_ranks(comm, assemble));

  std::vector<double> x(c.rhs.size(), 0.0);
  m.solve_ms = std::numeric_limits<double>::infinity();
  double spent = 0.0;
  try {
    for (int r = 0; r < s.reps; ++r) {
      assemble();                        // a fresh matrix, as in every real step: the PC is set up again
      sys.solver().clear_warm_starts();  // zero initial guess: the cost of a cold solve
      hydro::SolveStats st;
      const double t = timed_max_over_ranks(comm, [&] { st = sys.solve(c.rhs.data(), x.data(), 0); });
      m.solve_ms = std::min(m.solve_ms, 1e3 * t);
      m.iterations = st.iterations;
      ++m.reps;
      spent += t;
      if (spent > s.solve_budget) break;
    }
    m.true_residual = true_relative_residual(sys, c.rhs, x, comm);
  } catch (const hydro::SolverError& e) {
    m.status = "failed (" + short_reason(e.what()) + ")";
  } catch (const hydro::PetscCallError& e) {
    m.status = "error (" + std::string(e.what()).substr(0, 160) + ")";
  }
  return m;
}

// ---------------------------------------------------------------------------------------------
// Output

std::string fmt_ms(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v < 10 ? "%.2f" : (v < 1000 ? "%.1f" : "%.0f"), v);
  return buf;
}

std::string fmt_g(double v, int digits = 3) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string case_title(const PreparedCase& c, int ranks) {
  std::ostringstream o;
  o << "### " << c.spec.tag << ": N=" << c.spec.n << " phi=" << fmt_g(c.phi_actual, 4) << " drag=" << fmt_g(c.spec.drag)
    << " ranks=" << ranks << "\n\n"
    << "matrix pairs " << c.matrix_pairs << ", lubricated " << c.lubricated << ", with h < 0.01: " << c.close_pairs
    << ", smallest h " << fmt_g(c.min_gap) << "; dofs " << 6 * c.domain->global_particles() << "; configuration "
    << fmt_ms(c.seconds_generate) << " s, domain+pairs " << fmt_ms(1e3 * c.seconds_domain) << " ms\n\n"
    << "| PC (matrix) | its | true rel. residual | assembly ms | setup+solve ms | assembly+solve ms | reps | status |\n"
    << "|---|---|---|---|---|---|---|---|\n";
  return o.str();
}

std::string table_row(const Candidate& cand, const Measurement& m) {
  std::ostringstream o;
  const bool ok = m.status == "ok";
  const bool skipped = m.status.rfind("skipped", 0) == 0;
  o << "| " << cand.label << " | " << (ok ? std::to_string(m.iterations) : "-") << " | "
    << (ok ? fmt_g(m.true_residual, 2) : "-") << " | " << (skipped ? "-" : fmt_ms(m.assembly_ms)) << " | "
    << (ok ? fmt_ms(m.solve_ms) : "-") << " | " << (ok ? fmt_ms(m.assembly_ms + m.solve_ms) : "-") << " | " << m.reps
    << " | " << m.status << " |\n";
  return o.str();
}

std::string csv_header() {
  return "ranks,case,N,phi,drag,matrix_pairs,lubricated,pairs_h_below_0.01,min_h,pc,iterations,true_rel_residual,"
         "assembly_ms,solve_ms,reps,status\n";
}

std::string csv_row(const PreparedCase& c, int ranks, const Candidate& cand, const Measurement& m) {
  std::ostringstream o;
  o << ranks << ",\"" << c.spec.tag << "\"," << c.spec.n << "," << fmt_g(c.phi_actual, 4) << "," << c.spec.drag << ","
    << c.matrix_pairs << "," << c.lubricated << "," << c.close_pairs << "," << fmt_g(c.min_gap) << "," << cand.key
    << "," << m.iterations << "," << fmt_g(m.true_residual, 3) << "," << fmt_ms(m.assembly_ms) << ","
    << fmt_ms(m.solve_ms) << "," << m.reps << ",\"" << m.status << "\"\n";
  return o.str();
}

std::vector<CaseSpec> case_list(const Settings& s) {
  std::vector<CaseSpec> cases;
  for (int n : s.sizes)
    for (double phi : s.phis) cases.push_back({n, phi, 1.0, "main"});
  if (s.hard) {
    // (a) many pairs at gaps near delta; (b) near-singular: one-body drag 1e-8.
    cases.push_back({s.hard_size, 0.62, 1.0, "hard (a) phi 0.62 as generated", 0.0});
    cases.push_back({s.hard_size, 0.62, 1.0, "hard (a) phi 0.62 compressed to h_min 1e-3", 1e-3});
    cases.push_back({s.hard_size, 0.62, 1e-8, "hard (a+b) compressed to h_min 1e-3, drag 1e-8", 1e-3});
    cases.push_back({s.hard_size, 0.56, 1e-8, "hard (b) phi 0.56, drag 1e-8", 0.0});
  }
  return cases;
}

int run(int argc, char** argv, MPI_Comm comm) {
  Settings s;
  std::string pcs = "icc,pbjacobi,gamg,mumps,cholmod";
  bool no_hard = false, smoke = false;
  CLI::App app{"Resistance-solver benchmark (bench/results/resistance_solver/)"};
  app.add_option("--sizes", s.sizes, "particle numbers N")->delimiter(',');
  app.add_option("--phis", s.phis, "volume fractions")->delimiter(',');
  app.add_option("--pcs", pcs, "candidates: icc,pbjacobi,gamg,mumps,cholmod");
  app.add_flag("--no-hard", no_hard, "skip the hard cases");
  app.add_option("--hard-size", s.hard_size, "N of the hard cases");
  app.add_option("--reps", s.reps, "repetitions (minimum taken)")->check(CLI::Range(1, 1000));
  app.add_option("--solve-budget", s.solve_budget, "seconds of solves per candidate before repetitions stop");
  app.add_option("--max-direct-n", s.max_direct_size, "skip direct solvers above this N");
  app.add_option("--max-it", s.max_it, "CG iteration cap")->check(CLI::Range(1, 1000000));
  app.add_option("--seed", s.seed, "configuration seed");
  app.add_option("--csv", s.csv, "append CSV rows to this file (rank 0)");
  app.add_option("--machine", s.machine, "machine description for the header");
  app.add_option("--date", s.date, "date for the header");
  app.add_flag("--smoke", smoke, "tiny run (N=200, 1 rep, hard cases at N=200) for the ctest");
  app.allow_extras();  // PETSc options pass through
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (smoke) {
    s.sizes = {200};
    s.phis = {0.56};
    s.hard_size = 200;
    s.reps = 1;
  }
  s.hard = !no_hard;
  const auto all = all_candidates();
  std::vector<Candidate> chosen;
  for (const auto& key : split_csv(pcs)) chosen.push_back(find_candidate(all, key));

  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  std::string command;
  for (int k = 0; k < argc; ++k) command += (k ? " " : "") + std::string(argv[k]);
  std::ofstream csv;
  if (rank == 0) {
    std::printf(
        "## Resistance-solver benchmark\n\n- machine: %s\n- date: %s\n- ranks: %d\n- command: `%s`\n"
        "- CG, rtol %g on the unpreconditioned residual, cap %d iterations, zero initial guess;\n"
        "  times are wall-clock maxima over ranks, minimum over the repetitions\n\n",
        s.machine.c_str(), s.date.c_str(), ranks, command.c_str(), s.rtol, s.max_it);
    if (!s.csv.empty()) {
      const bool fresh = !std::ifstream(s.csv).good();
      csv.open(s.csv, std::ios::app);
      if (!csv) throw std::runtime_error("--csv: cannot open '" + s.csv + "' for appending");
      if (fresh) csv << csv_header();
    }
    std::fflush(stdout);
  }
  int counter = 0, errors = 0;
  for (const CaseSpec& spec : case_list(s)) {
    const double t0 = MPI_Wtime();
    Configuration config = generated(spec, s.seed);
    const double seconds_generate = MPI_Wtime() - t0;
    auto c = prepare_case(spec, config, comm);
    if (spec.compress_to_gap > 0.0) c = prepare_case(spec, compressed(config, c->min_gap, spec.compress_to_gap), comm);
    c->seconds_generate = seconds_generate;
    if (rank == 0) std::printf("%s", case_title(*c, ranks).c_str());
    for (const Candidate& cand : chosen) {
      Measurement m;
      if (cand.serial_only && ranks > 1) {
        m.status = "skipped (serial only)";
      } else if (cand.direct && spec.n > s.max_direct_size) {
        m.status = "skipped (N > --max-direct-n " + std::to_string(s.max_direct_size) + ")";
      } else {
        m = measure(*c, cand, "rb" + std::to_string(counter++) + "_", s, comm);
      }
      if (m.status.rfind("error", 0) == 0) ++errors;
      if (rank == 0) {
        std::printf("%s", table_row(cand, m).c_str());
        std::fflush(stdout);
        if (csv) csv << csv_row(*c, ranks, cand, m) << std::flush;
      }
    }
    if (rank == 0) std::printf("\n");
  }
  // A PETSc call error (not a convergence failure) means the benchmark itself is broken.
  return errors == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  int rc = 0;
  try {
    rc = run(argc, argv, PETSC_COMM_WORLD);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_resistance: %s\n", e.what());
    rc = 1;
  }
  PetscCall(PetscFinalize());
  return rc;
}
