// Replays a recorded step history through FlowStateDetector (bench/results/verdict_cost/):
// the detector only reads (time, strain, rate, largest non-affine speed) after each step and
// the run's dynamics do not depend on it until it ends the run, so a run recorded with one
// detector tells exactly where another would have stopped it.
//
//   jamflow_replay_verdict --stress S [--no-attraction] [--creep-ratio Q] [--creep-intervals K]
//                          [--creep-min-interval L] [--saturation-ratio R] [--no-speed] TRACE...
//
// TRACE: whitespace-separated rows "step time strain rate dt limit clipped max_speed ..."
// (the study trace of bench/results/verdict_cost/trace.patch), or a rheology.csv (header
// line starting with "strain,time,rate": rows of (strain, time, rate), no speed). Prints, per
// file: the first step with a verdict, its time and strain, and the rule that gave it.
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "jamflow/simulation/flow_state.hpp"

namespace {
struct Record {
  long step;
  double time, strain, rate, speed;
};

std::vector<Record> read_records(const std::string& path) {
  std::ifstream in(path);
  std::vector<Record> out;
  std::string line;
  bool csv = false;
  long row = 0;
  while (std::getline(in, line)) {
    if (line.rfind("strain,time,rate", 0) == 0) {
      csv = true;
      continue;
    }
    if (csv) {
      for (auto& ch : line)
        if (ch == ',') ch = ' ';
      std::istringstream s(line);
      Record r{row++, 0, 0, 0, 0};
      if (s >> r.strain >> r.time >> r.rate) out.push_back(r);
      continue;
    }
    std::istringstream s(line);
    Record r{};
    std::string limit;
    double dt = 0;
    int clipped = 0;
    if (s >> r.step >> r.time >> r.strain >> r.rate >> dt >> limit >> clipped >> r.speed) out.push_back(r);
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"replay a step history through the flow-state detector"};
  jamflow::simulation::FlowStateCriteria c;
  double stress = 1.0;
  bool no_attraction = false, no_speed = false;
  std::vector<std::string> files;
  app.add_option("--stress", stress, "imposed stress, sigma0")->required();
  app.add_flag("--no-attraction", no_attraction, "F_A = 0");
  app.add_flag("--no-speed", no_speed, "ignore the recorded speeds (strain only)");
  app.add_option("--creep-ratio", c.creep_ratio);
  app.add_option("--creep-intervals", c.creep_intervals);
  app.add_option("--creep-min-interval", c.creep_min_interval);
  app.add_option("--saturation-ratio", c.saturation_ratio);
  app.add_option("--rest-time", c.rest_time);
  app.add_option("--min-rest-time", c.min_rest_time);
  app.add_option("files", files)->required();
  CLI11_PARSE(app, argc, argv);
  c.attraction = !no_attraction;
  for (const auto& f : files) {
    jamflow::simulation::FlowStateDetector d(c, stress);
    const auto rec = read_records(f);
    bool called = false;
    for (const auto& r : rec) {
      d.record(r.time, r.strain, r.rate, no_speed ? 0.0 : r.speed);
      if (auto v = d.arrested(0.0)) {
        fmt::print("{}: {} by {} at step {} time {:.6g} strain {:.6g}\n", f, to_string(*v), d.arrest_rule(), r.step,
                   r.time, r.strain);
        called = true;
        break;
      }
    }
    if (!called)
      fmt::print("{}: no verdict in {} records (to time {:.6g}, strain {:.6g})\n", f, rec.size(),
                 rec.empty() ? 0.0 : rec.back().time, rec.empty() ? 0.0 : rec.back().strain);
  }
  return 0;
}
