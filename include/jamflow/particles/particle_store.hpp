#pragma once
// Per-rank particle storage (structure of arrays). Owned particles occupy [0, n_owned);
// ghosts (halo copies of particles owned by other ranks, or periodic partners) follow.
// Ghosts are exact copies of the owner's state; periodic and Lees-Edwards images are
// resolved at pair evaluation by jamflow::LeesEdwards::minimum_image, never stored.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "jamflow/geometry/lees_edwards.hpp"
#include "jamflow/geometry/vec3.hpp"

namespace jamflow {

using GlobalId = std::int64_t;

struct ParticleStore {
  std::vector<GlobalId> gid;
  std::vector<double> radius;  ///< in units of a (small radius = 1)
  std::vector<Vec3> position;  ///< wrapped into the primary box
  std::vector<Vec3> velocity;  ///< non-affine translational velocity U - U_inf(x)
  std::vector<Vec3> omega;     ///< non-affine angular velocity Omega - Omega_inf
  std::size_t n_owned = 0;

  std::size_t size() const { return gid.size(); }
  std::size_t n_ghost() const { return gid.size() - n_owned; }
  void clear() {
    resize(0);
    n_owned = 0;
  }
  void resize(std::size_t n) {
    gid.resize(n);
    radius.resize(n);
    position.resize(n);
    velocity.resize(n);
    omega.resize(n);
  }
  /// Append one particle (owned if called before any ghost exists).
  void push_back(GlobalId id, double a, const Vec3& x, const Vec3& u = {}, const Vec3& w = {}) {
    gid.push_back(id);
    radius.push_back(a);
    position.push_back(x);
    velocity.push_back(u);
    omega.push_back(w);
  }
  /// Drop all ghosts, keep owned particles.
  void drop_ghosts() { resize(n_owned); }
};

/// A whole configuration held in one place (initial conditions, file formats, tests):
/// particle k has global id k.
struct Configuration {
  Box box;
  double strain = 0.0;  ///< cumulative strain (fixes the Lees-Edwards shift)
  std::vector<double> radius;
  std::vector<Vec3> position;
  std::size_t size() const { return radius.size(); }
  /// Volume fraction sum(4/3 pi a^3) / V.
  double volume_fraction() const;
};

}  // namespace jamflow
