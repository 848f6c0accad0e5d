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

void ResistanceAssembler::prepare(const BlockMatrix& sys, const ParticleStore& s,
                                  const std::vector<neighbour::Pair>& list, const std::vector<char>& in_matrix,
                                  const std::vector<std::int64_t>& block) {
  auto slot = [&](std::size_t a, std::size_t b) {
    return sys.structure_slot(static_cast<PetscInt>(block[a]), static_cast<PetscInt>(block[b]));
  };
  diag_.resize(s.n_owned);
  for (std::size_t i = 0; i < s.n_owned; ++i) diag_[i] = slot(i, i);
  const std::size_t n = list.size();
  slot_ii_.assign(n, kNone);
  slot_ij_.assign(n, kNone);
  slot_ji_.assign(n, kNone);
  slot_jj_.assign(n, kNone);
  for (std::size_t k = 0; k < n; ++k) {
    if (!in_matrix[k]) continue;
    const auto i = list[k].i, j = list[k].j;
    if (i < s.n_owned) {
      slot_ii_[k] = diag_[i];
      slot_ij_[k] = slot(i, j);
    }
    if (j < s.n_owned) {
      slot_jj_[k] = diag_[j];
      slot_ji_[k] = slot(j, i);
    }
  }
  values_.assign(36 * sys.structure_blocks(), 0.0);
}

void ResistanceAssembler::submit(BlockMatrix& matrix) const { matrix.assemble_all(values_); }

void ResistanceAssembler::fill(const ParticleStore& s, const std::vector<pairs::PairState>& ps, double drag) {
  std::fill(values_.begin(), values_.end(), 0.0);
  auto add = [this](std::size_t slot, const Block6& b) {
    double* v = values_.data() + 36 * slot;
    for (int k = 0; k < 36; ++k) v[k] += b[k];
  };
  for (std::size_t i = 0; i < s.n_owned; ++i) {
    // One-body Stokes drag per 6 pi eta0: a for translation, (4/3) a^3 for rotation (docs/method.md section 2.4).
    double* v = values_.data() + 36 * diag_[i];
    const double a = s.radius[i];
    for (int k = 0; k < 3; ++k) {
      v[k * 6 + k] += drag * a;
      v[(k + 3) * 6 + k + 3] += drag * (4.0 / 3.0) * a * a * a;
    }
  }
  for (std::size_t k = 0; k < ps.size(); ++k) {
    const auto& p = ps[k];
    if (!(p.lubricated || p.contact)) continue;
    const interactions::PairBlocks b = p.blocks(p.owned_rows(s.n_owned));
    if (slot_ij_[k] != kNone) {
      add(slot_ii_[k], b.ii);
      add(slot_ij_[k], b.ij);
    }
    if (slot_ji_[k] != kNone) {
      add(slot_jj_[k], b.jj);
      add(slot_ji_[k], b.ji);
    }
  }
}

void assemble_resistance(ResistanceSystem& sys, const ParticleStore& s, const std::vector<pairs::PairState>& ps,
                         const std::vector<std::int64_t>& block, double drag) {
  std::vector<neighbour::Pair> list(ps.size());
  std::vector<char> active(ps.size());
  for (std::size_t k = 0; k < ps.size(); ++k) {
    list[k] = {ps[k].i, ps[k].j};
    active[k] = ps[k].lubricated || ps[k].contact;
  }
  ResistanceAssembler a;
  a.prepare(sys.blocks(), s, list, active, block);
  a.fill(s, ps, drag);
  a.submit(sys.blocks());
  sys.solver().matrix_assembled();
}

}  // namespace jamflow::hydro
