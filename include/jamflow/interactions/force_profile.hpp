#pragma once
// Tabulated conservative force profile F_R, F_A, F_total = F_R - F_A against surface gap h, for the
// paper's Fig. S1 (Singh et al. PRL 2019, Supplement). Positive F_total = net repulsion.
#include <iosfwd>
#include <vector>

#include "jamflow/interactions/conservative.hpp"

namespace jamflow::interactions {

struct ForceProfileRow {
  double h, repulsion, attraction, total;
};

/// n_points (>= 2) evenly spaced surface gaps from h_min to h_max (h_max > h_min), for radii a_i, a_j.
std::vector<ForceProfileRow> tabulate_force_profile(double ai, double aj, double debye_length,
                                                    const AttractionParams& attraction, double h_min, double h_max,
                                                    int n_points);

/// Writes the header "h,F_R,F_A,F_total" and one line per row (17 significant digits).
void write_force_profile_csv(std::ostream& out, const std::vector<ForceProfileRow>& rows);

}  // namespace jamflow::interactions
