// Solver-partition study (issue 4, the 2-rank speed-up at N = 2000): how many CG iterations does
// block Jacobi + ICC(0) need when the two blocks follow different partitions of the particles?
//
// Serial experiment (one process): it assembles R_FU for a configuration (an LF_DEM file, e.g. a
// run's final_configuration.dat, so that the gaps are those of a sheared steady state), then for
// every partition permutes the matrix so that part 0's block rows come first and solves
// R u = F with CG and PCBJACOBI with two blocks of those lengths (ICC(0) sub-blocks, positive-
// definite shift, rtol on the unpreconditioned residual, zero initial guess) -- the same solver
// that two ranks run, without the communication. Partitions:
//   one-block        the 1-rank preconditioner (reference)
//   columns-metis    the production decomposition (METIS on the x-column graph, 2 parts)
//   slab-y, slab-z   halves by the gradient / vorticity coordinate
//   graph-metis      METIS on the particle graph, edges unweighted
//   graph-weighted   METIS on the particle graph, edge weight ~ the coupling ||R_ij||_F
// Printed per partition: CG iterations (flow right-hand side and a fixed random one), pairs
// cut, their summed coupling norm relative to the total, and the part sizes.
//
// Usage: jamflow_partition_study --config FILE [--rtol 1e-6]
#include <metis.h>
#include <mpi.h>
#include <petscksp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <CLI/CLI.hpp>

#include "benchmark_model.hpp"
#include "jamflow/dynamics/domain.hpp"
#include "jamflow/hydro/assembly.hpp"
#include "jamflow/hydro/resistance_system.hpp"
#include "jamflow/pairs/interaction_model.hpp"
#include "jamflow/pairs/pair_state.hpp"
#include "jamflow/parallel/decomposition.hpp"
#include "jamflow/particles/lfdem_format.hpp"

namespace {

namespace hydro = jamflow::hydro;
namespace pairs = jamflow::pairs;
using jamflow::Configuration;
using jamflow::LeesEdwards;
using jamflow::ParticleStore;

#define CHK(call)                                                           \
  do {                                                                      \
    if ((call) != 0) throw std::runtime_error("PETSc call failed: " #call); \
  } while (0)

struct Graph {  // symmetric block graph of the matrix, without the diagonal
  std::vector<idx_t> xadj{0}, adjncy;
  std::vector<double> norm;  // ||R_ij||_F of each stored off-diagonal block
};

struct Study {
  int n = 0;
  hydro::MatrixTriplets triplets;
  std::vector<double> rhs_flow, rhs_random;
  std::vector<jamflow::Vec3> position;  // by block index
  std::vector<std::uint64_t> gid;       // by block index
  Configuration config;
  Graph graph;      // edge value: ||R_ij||_F
  Graph gap_graph;  // edge value: 1 / (max(h, 0) + delta), the lubrication singularity (what a
                    // decomposition can compute from positions alone, before any assembly)
};

Graph block_graph(const hydro::MatrixTriplets& t, int n) {
  // Accumulate squared entries per (block row, block column).
  std::vector<std::vector<std::pair<int, double>>> acc(n);
  for (std::size_t k = 0; k < t.values.size(); ++k) {
    const int bi = static_cast<int>(t.rows[k] / 6), bj = static_cast<int>(t.cols[k] / 6);
    if (bi == bj) continue;
    auto& r = acc[bi];
    if (r.empty() || r.back().first != bj) r.emplace_back(bj, 0.0);  // triplets are sorted
    r.back().second += t.values[k] * t.values[k];
  }
  Graph g;
  for (int i = 0; i < n; ++i) {
    // Row 6i+d lists every block column again: merge the partial sums of one block.
    std::sort(acc[i].begin(), acc[i].end());
    for (std::size_t k = 0; k < acc[i].size();) {
      const int j = acc[i][k].first;
      double s2 = 0.0;
      for (; k < acc[i].size() && acc[i][k].first == j; ++k) s2 += acc[i][k].second;
      if (s2 == 0.0) continue;  // a structural zero block (pair in the list, outside the cut-off)
      g.adjncy.push_back(j);
      g.norm.push_back(std::sqrt(s2));
    }
    g.xadj.push_back(static_cast<idx_t>(g.adjncy.size()));
  }
  return g;
}

std::vector<int> metis_parts(const Graph& g, int n, bool weighted) {
  idx_t nv = n, ncon = 1, nparts = 2, objval = 0;
  std::vector<idx_t> adjwgt(g.adjncy.size(), 1);
  if (weighted) {
    // Integer weights for METIS: the coupling norm relative to the weakest stored block, capped
    // so that the sum cannot overflow idx_t.
    const double lo = *std::min_element(g.norm.begin(), g.norm.end());
    for (std::size_t k = 0; k < adjwgt.size(); ++k)
      adjwgt[k] = static_cast<idx_t>(std::min(1e6, std::max(1.0, std::round(g.norm[k] / lo))));
  }
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED] = 20191;
  std::vector<idx_t> part(n, 0);
  std::vector<idx_t> xadj = g.xadj, adjncy = g.adjncy;
  if (METIS_PartGraphKway(&nv, &ncon, xadj.data(), adjncy.data(), nullptr, nullptr, adjwgt.data(), &nparts, nullptr,
                          nullptr, options, &objval, part.data()) != METIS_OK)
    throw std::runtime_error("METIS_PartGraphKway failed");
  return {part.begin(), part.end()};
}

// METIS on the weighted particle graph with the interior of every spatial part pinned: the
// particles farther than `reach` from any column of another part are merged into one vertex
// per part (weight = their count, edges summed), so METIS only re-routes the cut near the
// spatial boundaries, and the heavy merged vertices name the parts (part of merged vertex r
// -> r). Returns the spatial partition where the merged vertices do not land in distinct parts.
std::vector<int> pinned_parts(const Graph& g, const std::vector<int>& spatial, const std::vector<char>& pinned,
                              int nparts) {
  const int n = static_cast<int>(spatial.size());
  std::vector<int> vertex(n);  // reduced-graph vertex of every particle
  int nv = nparts;
  for (int b = 0; b < n; ++b) vertex[b] = pinned[b] ? spatial[b] : nv++;
  std::vector<idx_t> vwgt(nv, 0);
  for (int b = 0; b < n; ++b) ++vwgt[vertex[b]];
  std::vector<std::map<int, double>> adj(nv);
  for (int i = 0; i < n; ++i)
    for (idx_t k = g.xadj[i]; k < g.xadj[i + 1]; ++k) {
      const int u = vertex[i], v = vertex[g.adjncy[k]];
      if (u != v) adj[u][v] += g.norm[k];
    }
  double lo = std::numeric_limits<double>::infinity();
  for (const auto& a : adj)
    for (const auto& [v, w] : a) lo = std::min(lo, w);
  std::vector<idx_t> xadj{0}, adjncy, adjwgt;
  for (const auto& a : adj) {
    for (const auto& [v, w] : a) {
      adjncy.push_back(v);
      adjwgt.push_back(static_cast<idx_t>(std::min(1e6, std::max(1.0, std::round(w / lo)))));
    }
    xadj.push_back(static_cast<idx_t>(adjncy.size()));
  }
  idx_t nvt = nv, ncon = 1, np = nparts, objval = 0;
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED] = 20191;
  std::vector<idx_t> part(nv, 0);
  if (METIS_PartGraphKway(&nvt, &ncon, xadj.data(), adjncy.data(), vwgt.data(), nullptr, adjwgt.data(), &np, nullptr,
                          nullptr, options, &objval, part.data()) != METIS_OK)
    throw std::runtime_error("METIS_PartGraphKway failed");
  std::vector<int> rank_of_part(nparts, -1);
  for (int r = 0; r < nparts; ++r) {
    if (rank_of_part[part[r]] != -1) return spatial;  // two interiors in one part
    rank_of_part[part[r]] = r;
  }
  std::vector<int> out(n);
  for (int b = 0; b < n; ++b) out[b] = rank_of_part[part[vertex[b]]];
  return out;
}

std::vector<char> interior(const Study& s, const std::vector<int>& spatial, double reach) {
  const auto grid = jamflow::parallel::ColumnGrid::for_box(s.config.box, 2.0);
  std::vector<int> owners(grid.count(), -1);
  for (int b = 0; b < s.n; ++b) owners[grid.column_of(s.position[b])] = spatial[b];
  for (auto& o : owners) o = std::max(o, 0);
  std::vector<char> pinned(s.n);
  std::vector<int> near;
  for (int b = 0; b < s.n; ++b) {
    jamflow::parallel::owners_near(grid, owners, s.position[b], reach, near);
    pinned[b] = near.size() == 1 ? 1 : 0;
  }
  return pinned;
}

std::vector<int> slab_parts(const Study& s, int axis) {
  std::vector<int> order(s.n);
  std::iota(order.begin(), order.end(), 0);
  auto coord = [&](int b) { return axis == 1 ? s.position[b].y : s.position[b].z; };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return coord(a) < coord(b); });
  std::vector<int> part(s.n, 0);
  for (int k = s.n / 2; k < s.n; ++k) part[order[k]] = 1;
  return part;
}

std::vector<int> column_parts(const Study& s) {
  // As Domain::distribute with two ranks (target column width 2, particle counts per column).
  const auto grid = jamflow::parallel::ColumnGrid::for_box(s.config.box, 2.0);
  std::vector<int> counts(grid.count(), 0);
  for (const auto& x : s.position) ++counts[grid.column_of(x)];
  const auto owners = jamflow::parallel::partition_columns(grid, counts, 2);
  std::vector<int> part(s.n);
  for (int b = 0; b < s.n; ++b) part[b] = owners[grid.column_of(s.position[b])];
  return part;
}

struct Outcome {
  PetscInt its_flow = 0, its_random = 0;
  long cut_pairs = 0;
  double cut_norm_fraction = 0.0;
  int size0 = 0;
};

// Overlapping subdomains for PCASM (scalar rows of the permuted matrix): empty = block Jacobi.
struct Overlap {
  std::vector<std::vector<PetscInt>> subdomain, local;  // per part: with overlap, without
  PCASMType type = PC_ASM_BASIC;
  KSPType ksp = KSPCG;
};

PetscInt solve_count(Mat A, const std::vector<PetscInt>& lens, const std::vector<double>& rhs,
                     const std::vector<PetscInt>& new_of_old, double rtol, const Overlap* overlap = nullptr) {
  const PetscInt N = static_cast<PetscInt>(rhs.size());
  Vec b = nullptr, x = nullptr;
  CHK(VecCreateSeq(PETSC_COMM_SELF, N, &b));
  CHK(VecDuplicate(b, &x));
  for (PetscInt k = 0; k < N; ++k) CHK(VecSetValue(b, 6 * new_of_old[k / 6] + k % 6, rhs[k], INSERT_VALUES));
  CHK(VecAssemblyBegin(b));
  CHK(VecAssemblyEnd(b));
  KSP ksp = nullptr;
  CHK(KSPCreate(PETSC_COMM_SELF, &ksp));
  CHK(KSPSetOperators(ksp, A, A));
  CHK(KSPSetType(ksp, overlap ? overlap->ksp : KSPCG));
  CHK(KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED));
  if (overlap && std::string(overlap->ksp) == KSPGMRES) CHK(KSPSetPCSide(ksp, PC_RIGHT));
  CHK(KSPSetTolerances(ksp, rtol, PETSC_DEFAULT, PETSC_DEFAULT, 20000));
  PC pc = nullptr;
  CHK(KSPGetPC(ksp, &pc));
  PetscInt n_sub = 0;
  KSP* sub = nullptr;
  std::vector<IS> is, is_local;
  if (overlap) {
    CHK(PCSetType(pc, PCASM));
    for (std::size_t k = 0; k < overlap->subdomain.size(); ++k) {
      IS a = nullptr, b = nullptr;
      CHK(ISCreateGeneral(PETSC_COMM_SELF, static_cast<PetscInt>(overlap->subdomain[k].size()),
                          overlap->subdomain[k].data(), PETSC_COPY_VALUES, &a));
      CHK(ISCreateGeneral(PETSC_COMM_SELF, static_cast<PetscInt>(overlap->local[k].size()), overlap->local[k].data(),
                          PETSC_COPY_VALUES, &b));
      is.push_back(a);
      is_local.push_back(b);
    }
    CHK(PCASMSetLocalSubdomains(pc, static_cast<PetscInt>(is.size()), is.data(), is_local.data()));
    CHK(PCASMSetType(pc, overlap->type));
    CHK(PCASMSetOverlap(pc, 0));
    CHK(KSPSetUp(ksp));
    CHK(PCASMGetSubKSP(pc, &n_sub, nullptr, &sub));
  } else {
    CHK(PCSetType(pc, PCBJACOBI));
    CHK(PCBJacobiSetTotalBlocks(pc, static_cast<PetscInt>(lens.size()), lens.data()));
    CHK(KSPSetUp(ksp));
    CHK(PCBJacobiGetSubKSP(pc, &n_sub, nullptr, &sub));
  }
  for (PetscInt k = 0; k < n_sub; ++k) {
    PC sub_pc = nullptr;
    CHK(KSPGetPC(sub[k], &sub_pc));
    CHK(PCSetType(sub_pc, PCICC));
    CHK(PCFactorSetShiftType(sub_pc, MAT_SHIFT_POSITIVE_DEFINITE));
  }
  CHK(KSPSolve(ksp, b, x));
  PetscInt its = 0;
  KSPConvergedReason reason;
  CHK(KSPGetIterationNumber(ksp, &its));
  CHK(KSPGetConvergedReason(ksp, &reason));
  if (reason < 0) its = -its;
  KSPDestroy(&ksp);
  for (auto& i : is) ISDestroy(&i);
  for (auto& i : is_local) ISDestroy(&i);
  VecDestroy(&b);
  VecDestroy(&x);
  return its;
}

// `near_other[b]` lists the parts (other than b's own) whose subdomain b joins as overlap.
Outcome evaluate(const Study& s, const std::vector<int>& part, bool one_block, double rtol,
                 const std::vector<std::vector<int>>* near_other = nullptr, PCASMType asm_type = PC_ASM_BASIC,
                 KSPType ksp_type = KSPCG) {
  Outcome o;
  std::vector<PetscInt> new_of_old(s.n);
  PetscInt next = 0;
  for (int p = 0; p < 2; ++p)
    for (int b = 0; b < s.n; ++b)
      if (part[b] == p) new_of_old[b] = next++;
  o.size0 = static_cast<int>(std::count(part.begin(), part.end(), 0));
  double total = 0.0, cut = 0.0;
  for (int i = 0; i < s.n; ++i)
    for (idx_t k = s.graph.xadj[i]; k < s.graph.xadj[i + 1]; ++k) {
      total += s.graph.norm[k];
      if (part[i] != part[s.graph.adjncy[k]]) {
        cut += s.graph.norm[k];
        if (i < s.graph.adjncy[k]) ++o.cut_pairs;
      }
    }
  o.cut_norm_fraction = cut / total;

  Mat A = nullptr;
  CHK(MatCreateSeqBAIJ(PETSC_COMM_SELF, 6, 6 * s.n, 6 * s.n, 0, nullptr, &A));
  // Blocks per block row as stored by the engine (structural zero blocks included: they are
  // part of the ICC(0) pattern there). Scalar row 6i lists each block column once.
  std::vector<PetscInt> nnz(s.n, 0);
  for (std::size_t k = 0; k < s.triplets.values.size(); ++k)
    if (s.triplets.rows[k] % 6 == 0 && s.triplets.cols[k] % 6 == 0) ++nnz[new_of_old[s.triplets.rows[k] / 6]];
  CHK(MatSeqBAIJSetPreallocation(A, 6, 0, nnz.data()));
  for (std::size_t k = 0; k < s.triplets.values.size(); ++k) {
    const PetscInt r = 6 * new_of_old[s.triplets.rows[k] / 6] + s.triplets.rows[k] % 6;
    const PetscInt c = 6 * new_of_old[s.triplets.cols[k] / 6] + s.triplets.cols[k] % 6;
    CHK(MatSetValue(A, r, c, s.triplets.values[k], INSERT_VALUES));
  }
  CHK(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
  CHK(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
  CHK(MatSetOption(A, MAT_SYMMETRIC, PETSC_TRUE));
  std::vector<PetscInt> lens = one_block ? std::vector<PetscInt>{6 * s.n}
                                         : std::vector<PetscInt>{6 * o.size0, 6 * (s.n - o.size0)};
  Overlap ov;
  if (near_other) {
    ov.type = asm_type;
    ov.ksp = ksp_type;
    ov.subdomain.resize(2);
    ov.local.resize(2);
    for (int b = 0; b < s.n; ++b) {
      for (int d = 0; d < 6; ++d) {
        ov.local[part[b]].push_back(6 * new_of_old[b] + d);
        ov.subdomain[part[b]].push_back(6 * new_of_old[b] + d);
        for (int q : (*near_other)[b]) ov.subdomain[q].push_back(6 * new_of_old[b] + d);
      }
    }
    for (auto& v : ov.subdomain) std::sort(v.begin(), v.end());
    for (auto& v : ov.local) std::sort(v.begin(), v.end());
    o.size0 = static_cast<int>(ov.subdomain[0].size() / 6);
  }
  o.its_flow = solve_count(A, lens, s.rhs_flow, new_of_old, rtol, near_other ? &ov : nullptr);
  o.its_random = solve_count(A, lens, s.rhs_random, new_of_old, rtol, near_other ? &ov : nullptr);
  MatDestroy(&A);
  return o;
}

Study prepare(const std::string& path) {
  Study s;
  s.config = jamflow::read_lfdem_configuration(path);
  const pairs::InteractionModel model = jamflow::bench::benchmark_model(1.0);
  const double a_max = *std::max_element(s.config.radius.begin(), s.config.radius.end());
  const double skin = 0.4;
  const jamflow::neighbour::PairRange range = [&model](double ai, double aj) { return model.pair_range(ai, aj); };
  LeesEdwards le(s.config.box, s.config.strain);
  jamflow::dynamics::Domain domain(MPI_COMM_WORLD, s.config.box, model.pair_range(a_max, a_max), skin, 1.2);
  ParticleStore store;
  pairs::ContactBook contacts;
  domain.distribute(s.config, store);
  domain.rebuild(le, store, contacts, range);
  const auto in_matrix = pairs::matrix_pairs(le, store, domain.pairs(), model, skin);
  const auto states = pairs::evaluate_pairs(le, store, domain.pairs(), in_matrix, model);
  pairs::update_contacts(states, store, {}, {}, 0.0, pairs::ContactBook{}, contacts, model);  // overlaps -> contacts
  const auto structure = hydro::block_structure(store, domain.pairs(), in_matrix, domain.block_index());
  hydro::ResistanceSystem sys(MPI_COMM_WORLD, "study_", jamflow::bench::block_icc_options());
  sys.set_structure(static_cast<PetscInt>(store.n_owned), 0, structure);
  hydro::assemble_resistance(sys, store, states, domain.block_index(), model.drag);
  s.triplets = gather_triplets(sys.blocks());
  s.n = static_cast<int>(store.n_owned);

  const pairs::ForceTerms f = pairs::evaluate_forces(store, states, contacts, model);
  s.rhs_flow.assign(6 * s.n, 0.0);
  s.position.resize(s.n);
  for (int i = 0; i < s.n; ++i) {
    const auto b = domain.block_index()[i];
    s.position[b] = store.position[i];
    for (int d = 0; d < 6; ++d) s.rhs_flow[6 * b + d] = f.flow[6 * i + d] + f.of("repulsion")[6 * i + d];
  }
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  s.rhs_random.resize(6 * s.n);
  for (auto& v : s.rhs_random) v = normal(rng);
  s.graph = block_graph(s.triplets, s.n);
  s.gid.resize(s.n);
  for (int i = 0; i < s.n; ++i) s.gid[domain.block_index()[i]] = store.gid[i];
  std::vector<std::vector<std::pair<int, double>>> adj(s.n);
  for (std::size_t k = 0; k < domain.pairs().size(); ++k) {
    const auto& st = states[k];
    if (!st.lubricated && !st.contact) continue;
    const int bi = static_cast<int>(domain.block_index()[domain.pairs()[k].i]);
    const int bj = static_cast<int>(domain.block_index()[domain.pairs()[k].j]);
    const double w = 1.0 / (std::max(st.h, 0.0) + model.regularisation);
    adj[bi].emplace_back(bj, w);
    adj[bj].emplace_back(bi, w);
  }
  for (int i = 0; i < s.n; ++i) {
    std::sort(adj[i].begin(), adj[i].end());
    for (auto& [j, w] : adj[i]) {
      s.gap_graph.adjncy.push_back(j);
      s.gap_graph.norm.push_back(w);
    }
    s.gap_graph.xadj.push_back(static_cast<idx_t>(s.gap_graph.adjncy.size()));
  }
  return s;
}

int run(int argc, char** argv) {
  CLI::App app{"CG iterations of block Jacobi + ICC(0) with two blocks from different particle partitions"};
  std::string config, partition_from;
  double rtol = 1e-6;
  bool overlap_study = false;
  app.add_option("--config", config, "LF_DEM configuration file")->required()->check(CLI::ExistingFile);
  app.add_option("--partition-from", partition_from,
                 "compute the partitions on this configuration (same particles, e.g. an earlier one) "
                 "and apply them to --config: how stale may a partition be")
      ->check(CLI::ExistingFile);
  app.add_flag("--overlap", overlap_study,
               "instead: the columns partition with geometric overlap (PCASM basic/restricted)");
  app.add_option("--rtol", rtol, "CG relative tolerance (unpreconditioned residual)");
  app.allow_extras();
  CLI11_PARSE(app, argc, argv);
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size != 1) throw std::runtime_error("run on one process");

  const Study s = prepare(config);
  std::printf("N = %d, %zu stored entries, rtol %g\n\n", s.n, s.triplets.values.size(), rtol);
  std::printf(
      "| partition | part sizes | pairs cut | cut coupling / total | CG its (flow rhs) | CG its (random rhs) |\n");
  std::printf("|---|---|---|---|---|---|\n");
  auto row = [&](const char* name, const std::vector<int>& part, bool one) {
    const Outcome o = evaluate(s, part, one, rtol);
    std::printf("| %s | %d / %d | %ld | %.4f | %d | %d |\n", name, one ? s.n : o.size0, one ? 0 : s.n - o.size0,
                one ? 0L : o.cut_pairs, one ? 0.0 : o.cut_norm_fraction, static_cast<int>(o.its_flow),
                static_cast<int>(o.its_random));
    std::fflush(stdout);
  };
  const Study older = partition_from.empty() ? Study{} : prepare(partition_from);
  const Study& source = partition_from.empty() ? s : older;
  if (!partition_from.empty()) std::printf("(partitions computed on %s)\n\n", partition_from.c_str());
  // Map a partition of `source`'s blocks onto s's blocks through the particle ids.
  auto mapped = [&](const std::vector<int>& part) {
    if (&source == &s) return part;
    std::map<std::uint64_t, int> part_of_gid;
    for (int b = 0; b < source.n; ++b) part_of_gid[source.gid[b]] = part[b];
    std::vector<int> out(s.n);
    for (int b = 0; b < s.n; ++b) out[b] = part_of_gid.at(s.gid[b]);
    return out;
  };
  row("one-block", std::vector<int>(s.n, 0), true);
  row("columns-metis", mapped(column_parts(source)), false);
  row("slab-y", mapped(slab_parts(source, 1)), false);
  row("slab-z", mapped(slab_parts(source, 2)), false);
  row("graph-metis", mapped(metis_parts(source.graph, source.n, false)), false);
  row("graph-weighted (norms)", mapped(metis_parts(source.graph, source.n, true)), false);
  row("graph-weighted (gaps)", mapped(metis_parts(source.gap_graph, source.n, true)), false);
  const auto spatial = column_parts(source);
  if (overlap_study) {
    // Geometric overlap: a particle joins the subdomain of every other part that owns a column
    // within `width` of it (ranks_near's rule: the ghosts of that part within this width).
    const auto grid = jamflow::parallel::ColumnGrid::for_box(s.config.box, 2.0);
    std::vector<int> owners(grid.count(), 0);
    for (int b = 0; b < s.n; ++b) owners[grid.column_of(s.position[b])] = spatial[b];
    for (double width : {0.5, 1.0, 1.5, 2.0, 3.0}) {
      std::vector<std::vector<int>> near_other(s.n);
      std::vector<int> near;
      long extra = 0;
      for (int b = 0; b < s.n; ++b) {
        jamflow::parallel::owners_near(grid, owners, s.position[b], width, near);
        for (int q : near)
          if (q != spatial[b]) {
            near_other[b].push_back(q);
            ++extra;
          }
      }
      for (auto [type, ksp, label] :
           {std::tuple{PC_ASM_BASIC, KSPCG, "basic asm, cg"}, std::tuple{PC_ASM_RESTRICT, KSPCG, "restricted asm, cg"},
            std::tuple{PC_ASM_RESTRICT, KSPGMRES, "restricted asm, gmres"}}) {
        const Outcome o = evaluate(s, spatial, false, rtol, &near_other, type, ksp);
        std::printf("| columns + overlap %.1f (%ld rows), %s | %d (part 0 with overlap) | - | - | %d | %d |\n", width,
                    extra, label, o.size0, static_cast<int>(o.its_flow), static_cast<int>(o.its_random));
        std::fflush(stdout);
      }
    }
    return 0;
  }
  for (double reach : {1.0, 2.0, 3.0, 4.0, 6.0}) {
    const auto pinned = interior(source, spatial, reach);
    const auto part = pinned_parts(source.graph, spatial, pinned, 2);
    long moved = 0;
    for (int b = 0; b < source.n; ++b) moved += part[b] != spatial[b] ? 1 : 0;
    const std::string name = "pinned interiors, reach " + std::to_string(reach).substr(0, 3) + " (" +
                             std::to_string(moved) + " rows moved)";
    row(name.c_str(), mapped(part), false);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  PetscInitialize(&argc, &argv, nullptr, nullptr);
  int rc = 0;
  try {
    rc = run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "jamflow_partition_study: %s\n", e.what());
    rc = 1;
  }
  PetscFinalize();
  return rc;
}
