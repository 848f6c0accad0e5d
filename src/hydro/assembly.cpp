#include "jamflow/hydro/assembly.hpp"

#include <algorithm>

namespace jamflow::hydro {

std::vector<std::vector<PetscInt>> block_structure(const ParticleStore& s, const std::vector<neighbour::Pair>& list,
                                                   const std::vector<char>& in_matrix,
                                                   const std::vector<std::int64_t>& block) {
  std::vector<std::vector<PetscInt>> cols(s.n_owned);
  for (std::size_t i = 0; i < s.n_owned; ++i) cols[i].push_back(static_cast<PetscInt>(block[i]));
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (!in_matrix[k]) continue;
    const auto i = list[k].i, j = list[k].j;
    if (i < s.n_owned) cols[i].push_back(static_cast<PetscInt>(block[j]));
    if (j < s.n_owned) cols[j].push_back(static_cast<PetscInt>(block[i]));
  }
  for (auto& c : cols) {
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
  }
  return cols;
}

void assemble_resistance(ResistanceSystem& sys, const ParticleStore& s, const std::vector<pairs::PairState>& ps,
                         const std::vector<std::int64_t>& block, double drag) {
  // Diagonal blocks are summed locally first: one add_block per owned particle.
  std::vector<Block6> diag(s.n_owned);
  for (std::size_t i = 0; i < s.n_owned; ++i) {
    diag[i].fill(0.0);
    // One-body Stokes drag per 6 pi eta0: a for translation, (4/3) a^3 for rotation (method 2.4).
    const double a = s.radius[i];
    for (int k = 0; k < 3; ++k) {
      diag[i][k * 6 + k] = drag * a;
      diag[i][(k + 3) * 6 + k + 3] = drag * (4.0 / 3.0) * a * a * a;
    }
  }
  auto add_to = [](Block6& acc, const Block6& b) {
    for (int k = 0; k < 36; ++k) acc[k] += b[k];
  };
  sys.begin_assembly();
  for (const auto& p : ps) {
    if (!(p.lubricated || p.contact)) continue;
    const interactions::PairBlocks blocks = p.blocks();
    if (p.i < s.n_owned) {
      add_to(diag[p.i], blocks.ii);
      sys.add_block(static_cast<PetscInt>(block[p.i]), static_cast<PetscInt>(block[p.j]), blocks.ij);
    }
    if (p.j < s.n_owned) {
      add_to(diag[p.j], blocks.jj);
      sys.add_block(static_cast<PetscInt>(block[p.j]), static_cast<PetscInt>(block[p.i]), blocks.ji);
    }
  }
  for (std::size_t i = 0; i < s.n_owned; ++i)
    sys.add_block(static_cast<PetscInt>(block[i]), static_cast<PetscInt>(block[i]), diag[i]);
  sys.end_assembly();
}

}  // namespace jamflow::hydro
