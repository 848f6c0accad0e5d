#include <cmath>

#include "jamflow/particles/particle_store.hpp"

namespace jamflow {

double Configuration::volume_fraction() const {
  double v = 0.0;
  for (double a : radius) v += 4.0 / 3.0 * M_PI * a * a * a;
  return v / box.volume();
}

}  // namespace jamflow
