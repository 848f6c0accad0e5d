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
#include <iostream>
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
      const auto scene = jamflow::simulation::load_scene(a.restart + "/scene.toml");
      use_petsc_options(scene, a.petsc_args);
      return jamflow::simulation::restart_run(PETSC_COMM_WORLD, a.restart, o);
    }
    if (a.scene.empty()) {
      report("jamflow run: a scene file is required (or --restart DIR)");
      return jamflow::simulation::kBadInput;
    }
    if (!a.continue_from.empty() && !a.restart.empty()) {
      report("jamflow run: --continue-from and --restart exclude each other (allowed: one of them)");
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

}  // namespace

int main(int argc, char** argv) {
  set_mpi_transport_defaults();  // before MPI is initialised (by PetscInitialize)
  // Split argv at `--`: what follows belongs to PETSc.
  std::vector<std::string> petsc_args;
  int cli_argc = argc;
  for (int k = 1; k < argc; ++k)
    if (std::string(argv[k]) == "--") {
      cli_argc = k;
      for (int m = k + 1; m < argc; ++m) petsc_args.emplace_back(argv[m]);
      break;
    }
  // PETSc sees only the program name and the options after `--` (so that start-up options
  // such as -log_view work); jamflow's own arguments stay with CLI11.
  std::vector<char*> petsc_argv_store = {argv[0]};
  for (auto& a : petsc_args) petsc_argv_store.push_back(a.data());
  petsc_argv_store.push_back(nullptr);
  int petsc_argc = static_cast<int>(petsc_argv_store.size()) - 1;
  char** petsc_argv = petsc_argv_store.data();
  if (PetscInitialize(&petsc_argc, &petsc_argv, nullptr, nullptr) != 0) return 1;

  CLI::App app{"jamflow: stress-controlled lubrication-flow DEM of dense cohesive frictional suspensions"};
  app.set_version_flag("--version", JAMFLOW_VERSION);
  app.require_subcommand(1);

  RunArgs run;
  auto* run_cmd = app.add_subcommand("run", "run one scene (or continue one with --restart)");
  run_cmd->add_option("scene", run.scene, "scene file (TOML)");
  run_cmd->add_option("--set", run.sets, "override a scene key: section.key=value (repeatable)");
  run_cmd->add_option("--out", run.out, "output folder")->capture_default_str();
  run_cmd->add_option("--restart", run.restart, "continue the run in this folder from its checkpoint");
  run_cmd->add_option("--continue-from", run.continue_from,
                      "start from the final configuration of the finished run in this folder (adaptive kn "
                      "rescaled to the new stress)");
  run_cmd->add_flag("--quiet", run.quiet, "no progress output");
  run_cmd->add_flag("--verbose", run.verbose, "let HDF5 and PETSc print their full error traces too");

  std::string table, out_dir = "fit";
  jamflow::model::FitOptions fit_opts;
  auto* fit_cmd = app.add_subcommand("fit", "fit the constitutive model to a flow-curve table");
  fit_cmd->add_option("table", table, "table CSV (from jamflow collect)")->required();
  fit_cmd->add_option("--out", out_dir, "output folder")->capture_default_str();
  std::string fit_procedure = "jamflow";
  fit_cmd
      ->add_option("--procedure", fit_procedure,
                   "frictional fit: jamflow (f = measured frictional_fraction) or singh2018 (phi_J from the "
                   "eta^-1/2 limit lines, f fitted to eta_r; docs/model.md section 2)")
      ->check(CLI::IsMember({"jamflow", "singh2018"}))
      ->capture_default_str();
  fit_cmd
      ->add_option("--limit-stress-ratio", fit_opts.limit_stress_ratio,
                   "singh2018: frictional-limit rows need stress >= this x the table's largest stress")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  fit_cmd->add_flag("--free-n", fit_opts.free_n, "fit the Herschel-Bulkley exponent too");
  fit_cmd->add_flag("--skip-ill-posed", fit_opts.skip_ill_posed_curves,
                    "skip (and list in fit.json \"skipped\") Herschel-Bulkley curves that cannot be fitted");

  std::string fit_json, diagram_out = "diagram";
  double diagram_attraction = 0.3;
  jamflow::model::DiagramOptions diagram_opts;
  auto* diagram_cmd = app.add_subcommand("diagram", "flow-state diagram from a fit");
  diagram_cmd->add_option("fit", fit_json, "fit.json from jamflow fit")->required();
  diagram_cmd->add_option("--attraction", diagram_attraction, "F_A of the diagram")->capture_default_str();
  diagram_cmd->add_option("--out", diagram_out, "output folder")->capture_default_str();
  diagram_cmd->add_option("--table", diagram_opts.table_csv, "simulated points to classify");

  std::vector<std::string> run_dirs;
  auto* collect_cmd = app.add_subcommand("collect", "turn run folders (summary.json) into a flow-curve table");
  collect_cmd->add_option("runs", run_dirs, "run folders")->required();

  double fp_attraction = 0.3, fp_debye = 0.02, fp_smoothing = 0.1, fp_cutoff = 1.0, fp_ai = 1.0, fp_aj = 1.0;
  std::string fp_out;
  auto* fp_cmd = app.add_subcommand("force-profile", "tabulate the conservative force profile (Fig. S1)");
  fp_cmd->add_option("--attraction", fp_attraction, "F_A")->capture_default_str();
  fp_cmd->add_option("--debye-length", fp_debye, "lambda/a")->capture_default_str();
  fp_cmd->add_option("--smoothing", fp_smoothing, "H/abar")->capture_default_str();
  fp_cmd->add_option("--cutoff", fp_cutoff, "attraction cut-off / abar")->capture_default_str();
  fp_cmd->add_option("--ai", fp_ai, "radius of i")->capture_default_str();
  fp_cmd->add_option("--aj", fp_aj, "radius of j")->capture_default_str();
  fp_cmd->add_option("--out", fp_out, "CSV file (default stdout)");

  jamflow::campaign::CampaignOptions camp;
  auto* camp_cmd = app.add_subcommand("campaign", "run (or render job files for) a campaign of scenes");
  camp_cmd->add_option("campaign", camp.campaign_file, "campaign file (TOML)")->required();
  camp_cmd->add_option("--jobs", camp.jobs, "concurrent runs")->capture_default_str();
  camp_cmd->add_option("--ranks-per-job", camp.ranks_per_job, "MPI ranks per run")->capture_default_str();
  camp_cmd->add_flag("--fit", camp.fit, "fit the constitutive model to the collected table");
  camp_cmd->add_flag("--plots", camp.plots, "draw the flow-curve figures");
  camp_cmd->add_flag("--dry-run", camp.dry_run, "validate every point and print the plan");
  camp_cmd->add_option("--emit", camp.emit, "render cluster job files: slurm, pbs or mpirun");
  camp_cmd->add_option("--out", camp.emit_out, "folder for --emit");
  camp_cmd->add_option("--progress-interval", camp.progress_interval_s, "seconds between progress lines");

  jamflow::campaign::BoundaryOptions bnd;
  std::string bnd_engine;
  bool bnd_fresh = false;
  auto* bnd_cmd = app.add_subcommand("boundary", "locate the yield and shear-jamming stresses of a scene by bisection");
  bnd_cmd->add_option("scene", bnd.scene_file, "base scene file (TOML)")->required();
  bnd_cmd->add_option("--out", bnd.out_dir, "output folder: boundary.json and probes/ (required)");
  bnd_cmd->add_option("--find", bnd.find, "yield, jam or both")->capture_default_str();
  bnd_cmd->add_option("--from", bnd.from, "lowest stress probed, sigma0 (required)");
  bnd_cmd->add_option("--to", bnd.to, "highest stress probed, sigma0 (required)");
  bnd_cmd->add_option("--ratio", bnd.ratio, "stop once hi/lo <= ratio")->capture_default_str();
  bnd_cmd->add_option("--max-runs", bnd.max_runs, "at most this many runs (stresses x seeds)")->capture_default_str();
  bnd_cmd->add_option("--seeds", bnd.seeds, "particles.seed values run at every stress (default: the scene's)");
  bnd_cmd->add_option("--set", bnd.sets, "override a scene key for every probe: section.key=value (repeatable)");
  bnd_cmd->add_option("--jobs", bnd.jobs, "concurrent runs")->capture_default_str();
  bnd_cmd->add_option("--ranks-per-job", bnd.ranks_per_job, "MPI ranks per run")->capture_default_str();
  bnd_cmd->add_flag("--no-continuation", bnd_fresh, "start every probe from the scene's own configuration");
  bnd_cmd->add_flag("--quiet", bnd.quiet, "nothing on stdout (the result is in boundary.json)");
  // Tests point the search at a stand-in for `jamflow run` (tests/campaign/fake_jamflow.sh).
  bnd_cmd->add_option("--engine", bnd_engine, "the executable run for each probe")->group("");
  // CLI11 words its parse errors over two lines; `jamflow boundary` keeps to one, with the prefix
  // of its other errors (bad input).
  const bool boundary_args = cli_argc > 1 && std::string(argv[1]) == "boundary";

  int code = 0;
  try {
    app.parse(cli_argc, argv);
    // Library errors become jamflow's one-line messages; --verbose keeps the traces too.
    jamflow::io::set_hdf5_error_printing(run.verbose);
    jamflow::hydro::record_petsc_errors(run.verbose);
    run.petsc_args = petsc_args;
    if (*run_cmd)
      code = run_command(run);
    else if (*fit_cmd) {
      fit_opts.procedure = jamflow::model::frictional_procedure_from_string(fit_procedure);
      code = world_rank() == 0 ? jamflow::model::fit_command(table, out_dir, fit_opts) : 0;
    } else if (*diagram_cmd)
      code = world_rank() == 0
                 ? jamflow::model::diagram_command(fit_json, diagram_attraction, diagram_out, diagram_opts)
                 : 0;
    else if (*collect_cmd)
      code = world_rank() == 0 ? jamflow::model::collect_command(run_dirs, std::cout) : 0;
    else if (*camp_cmd) {
      camp.jamflow_executable = std::filesystem::canonical("/proc/self/exe").string();
      camp.petsc_options = petsc_args;
      // The runner launches processes; one rank drives it.
      code = world_rank() == 0 ? jamflow::campaign::campaign_command(camp) : 0;
    } else if (*bnd_cmd) {
      bnd.jamflow_executable = bnd_engine.empty() ? std::filesystem::canonical("/proc/self/exe").string()
                                                  : std::filesystem::absolute(bnd_engine).string();
      bnd.continuation = !bnd_fresh;
      bnd.petsc_options = petsc_args;
      // Like campaign: the probes are processes of their own, one rank drives them.
      code = world_rank() == 0 ? jamflow::campaign::boundary_command(bnd) : 0;
    } else if (*fp_cmd)
      code = force_profile_command(fp_attraction, fp_debye, fp_smoothing, fp_cutoff, fp_ai, fp_aj, fp_out);
  } catch (const CLI::ParseError& e) {
    if (boundary_args && e.get_exit_code() != 0) {
      report(std::string("boundary: ") + e.what());
      code = 2;
    } else if (world_rank() == 0)
      code = app.exit(e);
    else
      code = e.get_exit_code();
    if (code != 0) code = 2;
  } catch (const jamflow::InputError& e) {
    report(e.what());
    code = jamflow::simulation::kBadInput;
  } catch (const std::invalid_argument& e) {
    report(std::string("jamflow: ") + e.what());
    code = jamflow::simulation::kBadInput;
  } catch (const std::exception& e) {
    report(std::string("jamflow: ") + e.what());
    code = jamflow::simulation::kFailed;
  }
  MPI_Bcast(&code, 1, MPI_INT, 0, PETSC_COMM_WORLD);
  PetscFinalize();
  return code;
}
