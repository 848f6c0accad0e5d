// Range checks of the solver options (docs/solver.md, "Defaults").
#include "jamflow/hydro/solver_options.hpp"

#include <cmath>
#include <stdexcept>

namespace jamflow::hydro {
namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("hydro::SolverOptions: " + what);
}
}  // namespace

const char* to_string(PreconditionerKind kind) {
  return kind == PreconditionerKind::block_icc ? "block_icc" : "point_block_jacobi";
}

void SolverOptions::validate() const {
  require(rtol > 0.0 && rtol < 1.0, "rtol must be in (0, 1), got " + std::to_string(rtol));
  require(max_iterations >= 1, "max_iterations must be >= 1, got " + std::to_string(max_iterations));
  require(guess_depth >= 1, "guess_depth must be >= 1, got " + std::to_string(guess_depth));
  require(pc_lag >= 1, "pc_lag must be >= 1, got " + std::to_string(pc_lag));
  require(std::isfinite(overlap_width) && overlap_width >= 0.0,
          "overlap_width must be finite and >= 0, got " + std::to_string(overlap_width));
  require(overlap_width == 0.0 || preconditioner == PreconditionerKind::block_icc,
          "overlap_width > 0 needs preconditioner block_icc");
}

}  // namespace jamflow::hydro
