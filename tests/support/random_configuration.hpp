#pragma once
// Deterministic random bidisperse configurations for tests (overlaps allowed): the same
// on every rank, independent of the rank count.
#include <cmath>
#include <cstdint>
#include <random>

#include "jamflow/particles/particle_store.hpp"

namespace jamflow::test_support {

inline double unit_random(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// N spheres, radii 1 and 1.4 in equal volume fractions, cubic box at volume fraction phi.
inline Configuration random_bidisperse(std::size_t n, double phi, std::uint64_t seed) {
  Configuration c;
  const double v1 = 4.0 / 3.0 * M_PI, v2 = v1 * 1.4 * 1.4 * 1.4;
  const auto n1 = static_cast<std::size_t>(std::llround(n / (1.0 + v1 / v2)));
  double volume = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    c.radius.push_back(k < n1 ? 1.0 : 1.4);
    volume += k < n1 ? v1 : v2;
  }
  const double l = std::cbrt(volume / phi);
  c.box = {l, l, l};
  std::mt19937_64 rng(seed);
  for (std::size_t k = 0; k < n; ++k)
    c.position.push_back({l * unit_random(rng), l * unit_random(rng), l * unit_random(rng)});
  return c;
}

/// Owned particles of this rank: those whose position the decomposition assigns to it.
template <class Decomposition>
ParticleStore owned_part(const Configuration& c, const Decomposition& dec) {
  ParticleStore s;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (dec.owner_of(c.position[k]) == dec.rank()) s.push_back(static_cast<GlobalId>(k), c.radius[k], c.position[k]);
  s.n_owned = s.size();
  return s;
}

}  // namespace jamflow::test_support
