// Test fixture generator: writes a synthetic flow-curve table (model + noise, fixed seed, with
// made-up contribution and N2 columns for the plots), then runs fit_command and diagram_command
// on it. Usage: model_pipeline <out_dir>. The plot tests read what it writes.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "jamflow/model/commands.hpp"
#include "synthetic.hpp"

using namespace jamflow::model;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: model_pipeline <out_dir>\n";
    return 1;
  }
  const std::string out = argv[1];
  std::vector<FlowPoint> rows = testing::synthetic_table(testing::TruthSet{});
  for (FlowPoint& p : rows) {
    // Plot-only columns: a plausible split of eta_r and N2 (not model output, not tested).
    if (!p.flowing()) continue;
    const double contact = p.eta_r * p.frictional_fraction;
    p.contributions = {{"hydrodynamic", 2.0},
                       {"contact", contact},
                       {"repulsion", 0.6 * (p.eta_r - contact - 2.0)},
                       {"attraction", 0.4 * (p.eta_r - contact - 2.0)}};
    p.N2 = -0.4 * p.stress * (0.2 + p.frictional_fraction);
    p.N2_err = 0.05 * std::abs(p.N2);
    p.run_dir = "synthetic";
  }
  std::filesystem::create_directories(out);
  {
    std::ofstream table(out + "/table.csv");
    write_flow_table(rows, table);
  }
  if (fit_command(out + "/table.csv", out + "/fit", FitOptions{}) != 0) return 1;
  DiagramOptions options;
  options.table_csv = out + "/table.csv";
  return diagram_command(out + "/fit/fit.json", 0.3, out + "/diagram", options);
}
