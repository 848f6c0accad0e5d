// jamflow command line: the only place that knows about argv, exit codes and PETSc's
// global initialisation. Every subcommand is a thin adapter onto a library function.
#include <fmt/core.h>
#include <mpi.h>
#include <petscsys.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "jamflow/campaign/boundary.hpp"
#include "jamflow/campaign/campaign.hpp"
#include "jamflow/config/scene.hpp"
#include "jamflow/hydro/petsc_errors.hpp"
#include "jamflow/input_error.hpp"
#include "jamflow/interactions/force_profile.hpp"
#include "jamflow/io/h5_file.hpp"
#include "jamflow/model/commands.hpp"
#include "jamflow/simulation/continuation.hpp"
#include "jamflow/simulation/model_from_scene.hpp"
#include "jamflow/simulation/run.hpp"

#include "jamflow_version.hpp"  // generated at build time (cmake/JamflowVersion.cmake)

namespace {

int world_rank() {
  int r = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &r);
  return r;
}

/// Print a one-line error on rank 0 only (every rank fails identically on bad input).
void report(const std::string& msg) {
  if (world_rank() == 0) std::cerr << msg << std::endl;
}

/// PETSc options: everything after `--` goes to PetscInitialize, the scene's
/// solver.petsc_options into the options database; both unchanged, so -ksp_type, -pc_type,
/// ... pass straight through (command-line values win: they are inserted first). Both are
/// checked before the run starts, so that a bad one is bad input (exit 2), named in one line.
void use_petsc_options(const jamflow::config::Scene& scene, const std::vector<std::string>& after_dashes) {
  const jamflow::hydro::PetscOptionSource from_scene{"solver.petsc_options", jamflow::config::petsc_options(scene)};
  jamflow::hydro::insert_petsc_options(from_scene);
  jamflow::hydro::check_petsc_options(PETSC_COMM_WORLD, "", {{"after --", after_dashes}, from_scene});
}

struct RunArgs {
  std::string scene, out = "out", restart, continue_from;
  std::vector<std::string> sets;
  std::vector<std::string> petsc_args;  ///< after `--` (already in PETSc's database)
  bool quiet = false;
  bool verbose = false;
};

/// Stops every rank after an error that may be this rank's alone (the others may wait in a
/// collective call); bad input is found alike on every rank and needs no abort.
int stop_after_failure(const std::exception& e) {
  int size = 1;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  if (size == 1) {
    report(std::string("jamflow run: ") + e.what());
    return jamflow::simulation::kFailed;
  }
  std::cerr << "jamflow run: error on rank " << world_rank() << ": " << e.what() << std::endl;
  MPI_Abort(PETSC_COMM_WORLD, jamflow::simulation::kFailed);
  return jamflow::simulation::kFailed;
}

int run_command(const RunArgs& a) {
  jamflow::simulation::RunOptions o;
  o.out_dir = a.out;
  o.quiet = a.quiet;
  o.version = JAMFLOW_VERSION;
  o.petsc_prefix = "";
  try {
    if (!a.restart.empty()) {
      // A restart continues the run its folder describes; what would change it is refused,
      // not ignored (docs/output-formats.md, checkpoint.h5: edit DIR/scene.toml instead).
      const char* extra = !a.scene.empty()           ? "a scene file"
                          : !a.sets.empty()          ? "--set"
                          : !a.continue_from.empty() ? "--continue-from"
                                                     : nullptr;
      if (extra) {
        report(std::string("jamflow run: --restart DIR continues the run as DIR/scene.toml says; ") + extra +
               " does not apply (edit DIR/scene.toml instead)");
        return jamflow::simulation::kBadInput;
      }
      const auto scene = jamflow::simulation::load_scene(a.restart + "/scene.toml");
      use_petsc_options(scene, a.petsc_args);
      return jamflow::simulation::restart_run(PETSC_COMM_WORLD, a.restart, o);
    }
    if (a.scene.empty()) {
      report("jamflow run: a scene file is required (or --restart DIR)");
      return jamflow::simulation::kBadInput;
    }
    std::vector<std::string> sets = a.sets;
    if (!a.continue_from.empty()) {
      // The continuation's overrides first, so that the user's --set win.
      sets = jamflow::simulation::continuation_overrides(a.continue_from,
                                                         jamflow::simulation::load_scene(a.scene, a.sets));
      sets.insert(sets.end(), a.sets.begin(), a.sets.end());
    }
    const auto scene = jamflow::simulation::load_scene(a.scene, sets);
    use_petsc_options(scene, a.petsc_args);
    return jamflow::simulation::run_scene(PETSC_COMM_WORLD, scene, o);
  } catch (const jamflow::InputError& e) {
    // Scene, configuration, checkpoint, table and PETSc option errors alike: one line.
    report(e.what());
    return jamflow::simulation::kBadInput;
  } catch (const std::invalid_argument& e) {
    report(std::string("jamflow run: ") + e.what());
    return jamflow::simulation::kBadInput;
  } catch (const std::exception& e) {
    return stop_after_failure(e);
  }
}

int force_profile_command(double attraction, double debye, double smoothing, double cutoff, double ai, double aj,
                          const std::string& out) {
  if (!(std::isfinite(ai) && std::isfinite(aj) && ai > 0.0 && aj > 0.0))
    throw std::invalid_argument("force-profile: --ai and --aj must be finite and > 0");
  jamflow::interactions::AttractionParams p;
  p.contact_force = attraction;
  p.smoothing = smoothing;
  p.cutoff = cutoff;
  const auto rows = jamflow::interactions::tabulate_force_profile(ai, aj, debye, p, 0.0, 0.3, 301);
  if (world_rank() != 0) return 0;
  if (out.empty() || out == "-") {
    jamflow::interactions::write_force_profile_csv(std::cout, rows);
  } else {
    std::ofstream f(out);
    if (!f) throw std::runtime_error("cannot write " + out);
    jamflow::interactions::write_force_profile_csv(f, rows);
  }
  return 0;
}

/// Open MPI's shared-memory transport (vader) sends a message above its eager limit (4 KB by
/// default) by rendezvous: the send completes only once the receiver has entered MPI, so
/// each ghost exchange of a CG iteration (16-17 KB per rank at N = 2000 on 2 ranks) becomes a
/// two-way synchronisation of the ranks. With the limit at 32 KB the sender copies the
/// message out and goes on; the 2-rank step was 1-13 % faster in each of 5 interleaved
/// repetitions (bench/results/mpi_eager_limit/). Only a default: a value in the environment
/// (or `mpirun --mca btl_vader_eager_limit N`, which sets it) wins; other MPIs ignore it.
void set_mpi_transport_defaults() { setenv("OMPI_MCA_btl_vader_eager_limit", "32768", /*overwrite=*/0); }

/// argv split at `--`: jamflow's own arguments are argv[0, cli_argc), PETSc's follow the `--`.
struct SplitArgs {
  int cli_argc = 0;
  std::vector<std::string> petsc_args;
  /// The program name and petsc_args, null-terminated: PETSc keeps pointers into it, so it
  /// lives (with petsc_args) until PetscFinalize.
  std::vector<char*> petsc_argv;
};

SplitArgs split_at_dashes(int argc, char** argv) {
  SplitArgs s;
  s.cli_argc = argc;
  for (int k = 1; k < argc; ++k)
    if (std::string(argv[k]) == "--") {
      s.cli_argc = k;
      for (int m = k + 1; m < argc; ++m) s.petsc_args.emplace_back(argv[m]);
      break;
    }
  return s;
}

/// PETSc sees only the program name and the options after `--` (so that start-up options
/// such as -log_view work); jamflow's own arguments stay with CLI11. False if it failed.
bool initialize_petsc(char* program, SplitArgs& s) {
  s.petsc_argv = {program};
  for (auto& a : s.petsc_args) s.petsc_argv.push_back(a.data());
  s.petsc_argv.push_back(nullptr);
  int petsc_argc = static_cast<int>(s.petsc_argv.size()) - 1;
  char** petsc_argv = s.petsc_argv.data();
  return PetscInitialize(&petsc_argc, &petsc_argv, nullptr, nullptr) == 0;
}

/// A registered subcommand: its CLI11 node, and what it does (returning the exit code) once
/// the command line chose it. The action holds the variables its options write (run's are
/// main's: its --verbose sets the error printing of every subcommand).
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> action;
};

Command add_run(CLI::App& app, RunArgs& run) {
  auto* cmd = app.add_subcommand("run", "run one scene (or continue one with --restart)");
  cmd->add_option("scene", run.scene, "scene file (TOML)");
  cmd->add_option("--set", run.sets, "override a scene key: section.key=value (repeatable)");
  cmd->add_option("--out", run.out, "output folder")->capture_default_str();
  cmd->add_option("--restart", run.restart, "continue the run in this folder from its checkpoint");
  cmd->add_option("--continue-from", run.continue_from,
                  "start from the final configuration of the finished run in this folder (adaptive kn "
                  "rescaled to the new stress)");
  cmd->add_flag("--quiet", run.quiet, "no progress output");
  cmd->add_flag("--verbose", run.verbose, "let HDF5 and PETSc print their full error traces too");
  return {cmd, [&run] { return run_command(run); }};
}

struct FitArgs {
  std::string table, out_dir = "fit", procedure = "jamflow";
  jamflow::model::FitOptions opts;
};

Command add_fit(CLI::App& app) {
  auto a = std::make_shared<FitArgs>();
  auto* cmd = app.add_subcommand("fit", "fit the constitutive model to a flow-curve table");
  cmd->add_option("table", a->table, "table CSV (from jamflow collect)")->required();
  cmd->add_option("--out", a->out_dir, "output folder")->capture_default_str();
  cmd->add_option("--procedure", a->procedure,
                  "frictional fit: jamflow (f = measured frictional_fraction) or singh2018 (phi_J from the "
                  "eta^-1/2 limit lines, f fitted to eta_r; docs/model.md section 2)")
      ->check(CLI::IsMember({"jamflow", "singh2018"}))
      ->capture_default_str();
  cmd->add_option("--limit-stress-ratio", a->opts.limit_stress_ratio,
                  "singh2018: frictional-limit rows need stress >= this x the table's largest stress")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_flag("--free-n", a->opts.free_n, "fit the Herschel-Bulkley exponent too");
  cmd->add_flag("--skip-ill-posed", a->opts.skip_ill_posed_curves,
                "skip (and list in fit.json \"skipped\") Herschel-Bulkley curves that cannot be fitted");
  return {cmd, [a] {
            a->opts.procedure = jamflow::model::frictional_procedure_from_string(a->procedure);
            return world_rank() == 0 ? jamflow::model::fit_command(a->table, a->out_dir, a->opts) : 0;
          }};
}

struct DiagramArgs {
  std::string fit_json, out = "diagram";
  double attraction = 0.3;
  jamflow::model::DiagramOptions opts;
};

Command add_diagram(CLI::App& app) {
  auto a = std::make_shared<DiagramArgs>();
  auto* cmd = app.add_subcommand("diagram", "flow-state diagram from a fit");
  cmd->add_option("fit", a->fit_json, "fit.json from jamflow fit")->required();
  cmd->add_option("--attraction", a->attraction, "F_A of the diagram")->capture_default_str();
  cmd->add_option("--out", a->out, "output folder")->capture_default_str();
  cmd->add_option("--table", a->opts.table_csv, "simulated points to classify");
  return {cmd, [a] {
            return world_rank() == 0 ? jamflow::model::diagram_command(a->fit_json, a->attraction, a->out, a->opts) : 0;
          }};
}

Command add_collect(CLI::App& app) {
  auto run_dirs = std::make_shared<std::vector<std::string>>();
  auto* cmd = app.add_subcommand("collect", "turn run folders (summary.json) into a flow-curve table");
  cmd->add_option("runs", *run_dirs, "run folders")->required();
  return {cmd, [run_dirs] { return world_rank() == 0 ? jamflow::model::collect_command(*run_dirs, std::cout) : 0; }};
}

struct ForceProfileArgs {
  double attraction = 0.3, debye = 0.02, smoothing = 0.1, cutoff = 1.0, ai = 1.0, aj = 1.0;
  std::string out;
};

Command add_force_profile(CLI::App& app) {
  auto a = std::make_shared<ForceProfileArgs>();
  auto* cmd = app.add_subcommand("force-profile", "tabulate the conservative force profile (Fig. S1)");
  cmd->add_option("--attraction", a->attraction, "F_A")->capture_default_str();
  cmd->add_option("--debye-length", a->debye, "lambda/a")->capture_default_str();
  cmd->add_option("--smoothing", a->smoothing, "H/abar")->capture_default_str();
  cmd->add_option("--cutoff", a->cutoff, "attraction cut-off / abar")->capture_default_str();
  cmd->add_option("--ai", a->ai, "radius of i")->capture_default_str();
  cmd->add_option("--aj", a->aj, "radius of j")->capture_default_str();
  cmd->add_option("--out", a->out, "CSV file (default stdout)");
  return {cmd, [a] {
            return force_profile_command(a->attraction, a->debye, a->smoothing, a->cutoff, a->ai, a->aj, a->out);
          }};
}

Command add_campaign(CLI::App& app, const std::vector<std::string>& petsc_args) {
  auto camp = std::make_shared<jamflow::campaign::CampaignOptions>();
  auto* cmd = app.add_subcommand("campaign", "run (or render job files for) a campaign of scenes");
  cmd->add_option("campaign", camp->campaign_file, "campaign file (TOML)")->required();
  cmd->add_option("--jobs", camp->jobs, "concurrent runs")->capture_default_str();
  cmd->add_option("--ranks-per-job", camp->ranks_per_job, "MPI ranks per run")->capture_default_str();
  cmd->add_flag("--fit", camp->fit, "fit the constitutive model to the collected table");
  cmd->add_flag("--plots", camp->plots, "draw the flow-curve figures");
  cmd->add_flag("--dry-run", camp->dry_run, "validate every point and print the plan");
  cmd->add_option("--emit", camp->emit, "render cluster job files: slurm, pbs or mpirun");
  cmd->add_option("--out", camp->emit_out, "folder for --emit");
  cmd->add_option("--progress-interval", camp->progress_interval_s, "seconds between progress lines");
  return {cmd, [camp, &petsc_args] {
            camp->jamflow_executable = std::filesystem::canonical("/proc/self/exe").string();
            camp->petsc_options = petsc_args;
            // The runner launches processes; one rank drives it.
            return world_rank() == 0 ? jamflow::campaign::campaign_command(*camp) : 0;
          }};
}

struct BoundaryArgs {
  jamflow::campaign::BoundaryOptions opts;
  std::string engine;
  bool fresh = false;
};

void add_boundary_options(CLI::App& cmd, BoundaryArgs& a) {
  jamflow::campaign::BoundaryOptions& bnd = a.opts;
  cmd.add_option("scene", bnd.scene_file, "base scene file (TOML)")->required();
  cmd.add_option("--out", bnd.out_dir, "output folder: boundary.json and probes/ (required)");
  cmd.add_option("--find", bnd.find, "yield, jam or both")->capture_default_str();
  cmd.add_option("--from", bnd.from, "lowest stress probed, sigma0 (required)");
  cmd.add_option("--to", bnd.to, "highest stress probed, sigma0 (required)");
  cmd.add_option("--ratio", bnd.ratio, "stop once hi/lo <= ratio")->capture_default_str();
  cmd.add_option("--max-runs", bnd.max_runs, "at most this many runs (stresses x seeds)")->capture_default_str();
  cmd.add_option("--seeds", bnd.seeds, "particles.seed values run at every stress (default: the scene's)");
  cmd.add_option("--set", bnd.sets, "override a scene key for every probe: section.key=value (repeatable)");
  cmd.add_option("--jobs", bnd.jobs, "concurrent runs")->capture_default_str();
  cmd.add_option("--ranks-per-job", bnd.ranks_per_job, "MPI ranks per run")->capture_default_str();
  cmd.add_flag("--no-continuation", a.fresh, "start every probe from the scene's own configuration");
  cmd.add_flag("--quiet", bnd.quiet, "nothing on stdout (the result is in boundary.json)");
  // Tests point the search at a stand-in for `jamflow run` (tests/campaign/fake_jamflow.sh).
  cmd.add_option("--engine", a.engine, "the executable run for each probe")->group("");
}

Command add_boundary(CLI::App& app, const std::vector<std::string>& petsc_args) {
  auto a = std::make_shared<BoundaryArgs>();
  auto* cmd = app.add_subcommand("boundary", "locate the yield and shear-jamming stresses of a scene by bisection");
  add_boundary_options(*cmd, *a);
  return {cmd, [a, &petsc_args] {
            jamflow::campaign::BoundaryOptions& bnd = a->opts;
            bnd.jamflow_executable = a->engine.empty() ? std::filesystem::canonical("/proc/self/exe").string()
                                                       : std::filesystem::absolute(a->engine).string();
            bnd.continuation = !a->fresh;
            bnd.petsc_options = petsc_args;
            // Like campaign: the probes are processes of their own, one rank drives them.
            return world_rank() == 0 ? jamflow::campaign::boundary_command(bnd) : 0;
          }};
}

/// Exit code of a CLI11 parse "error" (--help and --version are ones with code 0, printed on
/// rank 0): 0 or 2 (bad input).
int parse_error_code(const CLI::App& app, const CLI::ParseError& e, bool boundary_args) {
  int code = 0;
  if (boundary_args && e.get_exit_code() != 0) {
    // CLI11 words its parse errors over two lines; `jamflow boundary` keeps to one, with the
    // prefix of its other errors (bad input).
    report(std::string("boundary: ") + e.what());
    code = 2;
  } else if (world_rank() == 0)
    code = app.exit(e);
  else
    code = e.get_exit_code();
  return code != 0 ? 2 : 0;
}

/// Parses jamflow's arguments and runs the chosen subcommand: the exit code it returned, or
/// that of what it threw (README.md, "Using it": 0 finished, 2 bad input, 3 failed, 4 wall limit).
int parse_and_dispatch(CLI::App& app, int argc, char** argv, const std::vector<Command>& commands, const RunArgs& run) {
  const bool boundary_args = argc > 1 && std::string(argv[1]) == "boundary";
  try {
    app.parse(argc, argv);
    // Library errors become jamflow's one-line messages; --verbose keeps the traces too.
    jamflow::io::set_hdf5_error_printing(run.verbose);
    jamflow::hydro::record_petsc_errors(run.verbose);
    for (const Command& c : commands)
      if (*c.app) return c.action();
    return 0;
  } catch (const CLI::ParseError& e) {
    return parse_error_code(app, e, boundary_args);
  } catch (const jamflow::InputError& e) {
    report(e.what());
    return jamflow::simulation::kBadInput;
  } catch (const std::invalid_argument& e) {
    report(std::string("jamflow: ") + e.what());
    return jamflow::simulation::kBadInput;
  } catch (const std::exception& e) {
    report(std::string("jamflow: ") + e.what());
    return jamflow::simulation::kFailed;
  }
}

}  // namespace

int main(int argc, char** argv) {
  set_mpi_transport_defaults();  // before MPI is initialised (by PetscInitialize)
  SplitArgs args = split_at_dashes(argc, argv);
  if (!initialize_petsc(argv[0], args)) return 1;

  CLI::App app{"jamflow: stress-controlled lubrication-flow DEM of dense cohesive frictional suspensions"};
  app.set_version_flag("--version", JAMFLOW_VERSION);
  app.require_subcommand(1);
  RunArgs run;
  run.petsc_args = args.petsc_args;
  // Registered in the order `jamflow --help` lists them.
  const std::vector<Command> commands = {add_run(app, run),
                                         add_fit(app),
                                         add_diagram(app),
                                         add_collect(app),
                                         add_force_profile(app),
                                         add_campaign(app, args.petsc_args),
                                         add_boundary(app, args.petsc_args)};
  int code = parse_and_dispatch(app, args.cli_argc, argv, commands, run);
  MPI_Bcast(&code, 1, MPI_INT, 0, PETSC_COMM_WORLD);
  PetscFinalize();
  return code;
}
