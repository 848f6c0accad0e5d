#include "jamflow/simulation/run.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>

#include "fault_injection.hpp"
#include "jamflow/dynamics/integrator.hpp"
#include "jamflow/hydro/solve_diagnostics.hpp"
#include "jamflow/input_error.hpp"
#include "jamflow/io/atomic_file.hpp"
#include "jamflow/io/snapshot.hpp"
#include "jamflow/pairs/kinds.hpp"
#include "jamflow/particles/initial_configuration.hpp"
#include "jamflow/particles/lfdem_format.hpp"
#include "jamflow/simulation/checkpoint.hpp"
#include "jamflow/simulation/flow_state.hpp"
#include "jamflow/simulation/model_from_scene.hpp"
#include "jamflow/simulation/solver_options.hpp"
#include "jamflow/simulation/statistics.hpp"

namespace jamflow::simulation {

namespace {

namespace fs = std::filesystem;
using dynamics::Control;
using parallel::AgreedFailure;
using parallel::Stage;

struct Paths {
  std::string dir;
  std::string scene() const { return dir + "/scene.toml"; }
  std::string checkpoint() const { return dir + "/checkpoint.h5"; }
  std::string rheology() const { return dir + "/rheology.csv"; }
  std::string summary() const { return dir + "/summary.json"; }
  std::string timings() const { return dir + "/timings.json"; }
  std::string failure() const { return dir + "/failure.json"; }
  std::string final_configuration() const { return dir + "/final_configuration.dat"; }
  std::string snapshot(long long k) const { return fmt::format("{}/snapshots/snapshot_{:05d}.h5", dir, k); }
};

/// Accumulated wall time per phase (reported in timings.json).
struct Timings {
  dynamics::PhaseSeconds phases;  ///< the steps' StepReport::seconds, summed
  double output = 0, total = 0, startup = 0;
  long long steps = 0, cg_iterations = 0, rebuilds = 0, rebalances = 0, restructures = 0;
  /// Steps whose dt each rule of the step rule set, and steps shortened to hit an output point.
  std::array<long long, static_cast<std::size_t>(dynamics::StepLimit::count)> limits{};
  long long clipped = 0;
  void add(const dynamics::StepReport& r) {
    ++limits[static_cast<std::size_t>(r.limit)];
    clipped += r.clipped ? 1 : 0;
    phases += r.seconds;
    ++steps;
    cg_iterations += r.cg_iterations;
    rebuilds += r.rebuilt ? 1 : 0;
    rebalances += r.rebalanced ? 1 : 0;
    restructures += r.restructured ? 1 : 0;
  }
};

class Run {
 public:
  Run(MPI_Comm comm, config::Scene scene, RunOptions options)
      : comm_(comm), scene_(std::move(scene)), opt_(std::move(options)), paths_{opt_.out_dir},
        model_(model_from_scene(scene_, opt_.extra_forces)), contact_(contact_settings(scene_)),
        agreement_(comm, "jamflow run") {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
    faults_ = FaultInjector::from_environment(rank_, opt_.out_dir);
    apply_test_file_size_limit();
    if (faults_) {
      agreement_.set_injector([this](Stage s, bool at_start) { faults_->at(s, at_start); });
      agreement_.set_nan_injector([this](Stage s) { return faults_->nan_due(s); });
    }
    // A rank that must stop every rank alone (docs/architecture.md, "Failure protocol") leaves
    // failure.json too.
    agreement_.set_last_words([this](const std::string& line, Stage s) { write_failure(line, s, rank_); });
    drive_.control = scene_.shear.control == config::ShearControl::stress ? Control::stress : Control::rate;
    drive_.target = drive_.control == Control::stress ? *scene_.shear.stress : *scene_.shear.rate;
  }

  int start_fresh();
  int start_from_checkpoint();

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  config::Scene scene_;
  RunOptions opt_;
  Paths paths_;
  pairs::InteractionModel model_;
  ContactSettings contact_;  ///< [contact]: the stiffness control (kn itself lives in model_)
  /// Every rank stops together when any fails (docs/architecture.md, "Failure protocol").
  parallel::FailureAgreement agreement_;
  std::optional<FaultInjector> faults_;  ///< test-only (JAMFLOW_INJECT_FAULT)
  dynamics::ShearDrive drive_;
  dynamics::SimulationState state_;
  std::optional<dynamics::Domain> domain_;
  std::optional<dynamics::VelocitySolver> solver_;
  std::optional<dynamics::Integrator> integrator_;
  std::optional<io::AtomicCsvTable> table_;
  std::vector<RheologyRow> rows_;
  std::optional<FlowStateDetector> detector_;
  Clocks clocks_;
  Timings timings_;
  double wall_start_ = 0.0, last_checkpoint_wall_ = 0.0, last_progress_wall_ = 0.0;
  double strain_start_ = 0.0;
  /// Why the run ended (summary.json `end_reason`): "strain" (shear.strain completed),
  /// "target_error" (statistics.target_error reached), "arrested", or "max_time".
  std::string end_reason_;
  std::string arrest_rule_;  ///< the arrest test that ended the run (summary.json `arrest_rule`), or ""

  std::vector<double> rank_loads_;  ///< rank 0: per rank owned, ghosts, phase seconds

  bool root() const { return rank_ == 0; }
  /// Every rank holds the same rows (reduced values), so every rank decides alike.
  bool target_error_reached() const;
  void check_box(const Configuration& config, const std::string& source) const;
  void build_engine(const Configuration& config, const std::vector<int>& owners);
  void resume_rheology(double strain_reached);
  int loop();
  void steps_until_done(std::optional<FlowState>& verdict, double strain_end);
  int fail_agreed(const AgreedFailure& e);  ///< every rank knows the failure: stop, keep the checkpoint
  int fail_alone(const std::string& why);   ///< outside any stage: possibly this rank only; aborts all
  /// failure.json (rank < 0: every rank failed alike); never throws (the disk may be full).
  void write_failure(const std::string& why, Stage stage, int rank) const;
  /// Where the run is, for failure messages and the fault injection.
  void mark_position() {
    agreement_.set_position(state_.step, run_strain());
    if (faults_) faults_->set_step(state_.step);
  }
  std::function<void()> write_hook(Stage s) { return faults_ ? faults_->write_hook(s) : std::function<void()>{}; }
  void write_row();
  void adapt_stiffness(double max_overlap);
  void adapt_stiffness_between_rows();
  void checkpoint();
  void snapshot();
  void finish(FlowState state);
  void write_outputs(FlowState state, const Configuration& final_config);
  void gather_rank_loads();                ///< collective: rank_loads_ on rank 0
  nlohmann::json rank_loads_json() const;  ///< rank 0: per-rank loads and imbalance
  nlohmann::json dt_limits_json() const;   ///< steps per rule that set dt (this run's steps)
  void progress(bool force);
  double elapsed() const { return MPI_Wtime() - wall_start_; }
  /// The clocks as a checkpoint written now records them: this segment's wall seconds (rank
  /// 0's, so that every rank writes the same attribute) added to the earlier ones, if known.
  Clocks clocks_through_now() const {
    double now = elapsed();
    MPI_Bcast(&now, 1, MPI_DOUBLE, 0, comm_);
    Clocks c = clocks_;
    if (c.earlier_segments >= 0 && c.earlier_wall_seconds >= 0.0) {
      c.earlier_wall_seconds += now;
      c.earlier_segments += 1;
    }
    return c;
  }
  /// Strain of this run: the box's cumulative strain (which fixes the Lees-Edwards shift of
  /// the starting configuration) minus its value at the start.
  double run_strain() const { return state_.le.strain() - strain_start_; }
};

void Run::check_box(const Configuration& config, const std::string& source) const {
  // Each edge must exceed twice the pair-list range (interaction range + skin), or the
  // minimum image is ambiguous. The Domain checks the same; this check comes first so that
  // the message names where the configuration came from, and before anything is written.
  double a_max = 0.0;
  for (double a : config.radius) a_max = std::max(a_max, a);
  try {
    neighbour::VerletList(model_.pair_range(a_max, a_max), scene_.neighbour.skin).check_box(config.box);
  } catch (const std::invalid_argument& e) {
    throw InputError(source + ": " + e.what());
  }
}

void Run::build_engine(const Configuration& config, const std::vector<int>& owners) {
  state_.le = LeesEdwards(config.box, config.strain);
  double a_max = 0.0;
  for (double a : config.radius) a_max = std::max(a_max, a);
  domain_.emplace(comm_, config.box, model_.pair_range(a_max, a_max), scene_.neighbour.skin,
                  scene_.decomposition.repartition_threshold);
  solver_.emplace(comm_, opt_.petsc_prefix, solver_options(scene_.solver));
  integrator_.emplace(*domain_, *solver_, model_, step_settings(scene_));
  integrator_->set_failure_agreement(&agreement_);
  if (scene_.decomposition.balance == config::Balance::time)
    integrator_->enable_time_balance(scene_.decomposition.balance_interval, scene_.decomposition.balance_threshold);
  domain_->distribute(config, state_.particles, owners);
  integrator_->rebuild(state_, owners.empty() ? dynamics::Repartition::on_imbalance : dynamics::Repartition::never);
  FlowStateCriteria c;
  c.rest_rate_fraction = scene_.state.rest_rate_fraction;
  c.rest_strain = scene_.state.rest_strain;
  c.rest_time = scene_.state.rest_time;
  c.jam_stress = scene_.state.jam_stress;
  c.saturation_ratio = scene_.state.saturation_ratio;
  c.min_rest_time = scene_.state.min_rest_time;
  c.creep_ratio = scene_.state.creep_ratio;
  c.creep_intervals = scene_.state.creep_intervals;
  c.creep_min_interval = scene_.state.creep_min_interval;
  c.attraction = model_.has_attraction();
  detector_.emplace(c, drive_.control == Control::stress ? drive_.target : 0.0);
}

Configuration initial_configuration(const config::Scene& s) {
  if (!s.particles.configuration.empty()) return read_lfdem_configuration(s.particles.configuration);
  InitSpec spec;
  spec.count = static_cast<std::size_t>(s.particles.count);
  spec.volume_fraction = s.particles.volume_fraction;
  spec.size_ratio = s.particles.size_ratio;
  spec.small_volume_share = s.particles.small_volume_share;
  spec.seed = s.particles.seed;
  return generate_configuration(spec);
}

int Run::start_fresh() {
  wall_start_ = MPI_Wtime();
  // The configuration is read and checked before anything is written: a bad file leaves
  // no run folder behind that a campaign would take for a started run.
  Configuration config = initial_configuration(scene_);
  check_box(config, scene_.particles.configuration.empty() ? "jamflow run: generated configuration"
                                                           : "LF_DEM configuration " + scene_.particles.configuration);
  if (root()) {
    io::ensure_directory(paths_.dir);
    io::write_file_atomically(paths_.scene(), config::to_toml(scene_));
  }
  MPI_Barrier(comm_);
  // A configuration file may carry a Lees-Edwards shift (a continued stress sweep): keep it
  // (positions are wrapped with it) and count this run's strain from there.
  build_engine(config, {});
  integrator_->initialise_contacts(state_);
  strain_start_ = config.strain;
  clocks_.next_output = scene_.output.data_interval;
  clocks_.next_snapshot = scene_.output.snapshot_interval > 0 ? 0.0 : -1.0;
  clocks_.next_checkpoint = scene_.output.checkpoint_interval > 0 ? scene_.output.checkpoint_interval : -1.0;
  table_.emplace(paths_.rheology(), rheology_header(pairs::contribution_names(model_)));
  last_checkpoint_wall_ = elapsed();
  try {
    mark_position();
    write_row();  // the configuration at strain 0
    if (clocks_.next_snapshot == 0.0) snapshot();
  } catch (const AgreedFailure& e) {
    return fail_agreed(e);
  }
  return loop();
}

int Run::start_from_checkpoint() {
  wall_start_ = MPI_Wtime();
  Checkpoint c = read_checkpoint(comm_, paths_.checkpoint());
  const bool same_ranks = c.ranks == size_;
  check_box(c.configuration, "checkpoint '" + paths_.checkpoint() + "'");
  try {
    build_engine(c.configuration, same_ranks ? c.owners : std::vector<int>{});
  } catch (const std::invalid_argument& e) {
    // What the engine refuses in a checked checkpoint (an owner table that does not fit its
    // box's columns) is still the file's fault.
    throw InputError("checkpoint '" + paths_.checkpoint() + "': " + e.what());
  }
  state_.time = c.time;
  state_.step = c.step;
  state_.dt_error_cap = c.dt_error_cap;
  state_.contacts.restore(c.contacts, state_.particles);
  model_.set_normal_stiffness(c.kn);
  clocks_ = c.clocks;
  detector_->restore(c.flow_state);
  strain_start_ = c.strain_start;
  resume_rheology(c.configuration.strain - c.strain_start);
  // What a killed segment left half-written under temporary names is not needed: the
  // checkpoint just read is whole (docs/output-formats.md, "Atomic writing").
  if (root()) io::remove_stale_temporaries(paths_.dir);
  last_checkpoint_wall_ = elapsed();
  if (root() && !opt_.quiet)
    fmt::print("restart: strain {:.6g} at step {} from {} ({} rank(s){})\n", run_strain(), state_.step,
               paths_.checkpoint(), c.ranks, same_ranks ? "" : ", repartitioned for the new rank count");
  return loop();
}

void Run::resume_rheology(double strain_reached) {
  table_.emplace(io::AtomicCsvTable::resume(paths_.rheology(), rheology_header(pairs::contribution_names(model_)),
                                            strain_reached + 1e-12));
  rows_ = rheology_rows(*table_);
}

void Run::write_row() {
  const double t0 = MPI_Wtime();
  stress::StressBreakdown b;
  const dynamics::Motion m = integrator_->evaluate(state_, drive_, &b);
  const dynamics::Observables o = integrator_->observe(state_);
  const SymTensor total = b.total();
  RheologyRow r;
  r.strain = run_strain();
  r.time = state_.time;
  r.rate = m.rate;
  r.stress = total.xy;
  auto eta = [&](double sxy) { return m.rate != 0.0 ? sxy / m.rate : std::nan(""); };
  r.eta_r = eta(total.xy);
  for (const SymTensor& part : b.parts) r.eta_parts.push_back(eta(part.xy));
  r.N1 = total.xx - total.yy;  // docs/conventions.md: N1 = s_xx - s_yy, N2 = s_yy - s_zz
  r.N2 = total.yy - total.zz;
  r.pressure = -total.trace() / 3.0;
  r.contacts_per_particle = o.contacts_per_particle;
  r.frictional_fraction = o.frictional_fraction;
  r.min_gap = o.min_gap;
  r.max_overlap = std::max(o.max_overlap, clocks_.interval.max_overlap);
  r.dt = clocks_.interval.mean_dt();
  r.cg_iterations = clocks_.interval.steps > 0 ? static_cast<double>(clocks_.interval.cg) / clocks_.interval.steps
                                               : m.cg_iterations;
  r.kn = model_.contact.kn;
  rows_.push_back(r);
  // Only rank 0 writes: an I/O error there is agreed on before anything collective follows.
  agreement_.run(Stage::output, [&] {
    if (root()) table_->append_row(to_values(r));
  });
  // Adapt on the overlaps since the last adaptation: the row interval's, unless a slow run
  // adapted between rows (adapt_steps).
  if (rows_.size() > 1 && contact_.stiffness == ContactStiffness::adaptive)
    adapt_stiffness(std::max(o.max_overlap, clocks_.since_adaptation.max_overlap));
  clocks_.interval = Interval{};
  clocks_.since_adaptation = AdaptationWindow{};
  timings_.output += MPI_Wtime() - t0;
}

void Run::adapt_stiffness(double max_overlap) {
  // Overlap ~ force / kn: scale kn towards target, limited per output interval so that a
  // single noisy interval cannot swing it (docs/flow-states.md, "contact stiffness").
  if (max_overlap <= 0.0) return;
  const double factor = std::clamp(max_overlap / contact_.overlap_target, 0.7, 1.5);
  model_.set_normal_stiffness(std::clamp(model_.contact.kn * factor, kAdaptiveKnMin, kAdaptiveKnMax));
}

void Run::adapt_stiffness_between_rows() {
  // A creeping or arresting run writes rows rarely (they come every data_interval of strain),
  // and its kn would stay where a faster phase left it: too stiff, so the tangential and
  // normal contact modes hold dt far below what the physics needs (docs/flow-states.md,
  // "Contact stiffness"). Every rank holds the same reduced overlap and step count.
  if (contact_.stiffness != ContactStiffness::adaptive) return;
  if (clocks_.since_adaptation.steps < contact_.adapt_steps) return;
  adapt_stiffness(clocks_.since_adaptation.max_overlap);
  clocks_.since_adaptation = AdaptationWindow{};
}

void Run::checkpoint() {
  // Rebuild first, in this run and in any restart from this file alike, so that the
  // continuation sees the same pair order, ownership and (cold) warm starts: restarts are
  // bitwise identical on the same rank count.
  integrator_->rebuild(state_, dynamics::Repartition::on_imbalance);
  // The writer agrees on every write (io::H5Writer): a failure ends on all ranks together,
  // with the previous checkpoint still under its name.
  agreement_.run(Stage::checkpoint, [&] {
    write_checkpoint(comm_, paths_.checkpoint(), state_, domain_->decomposition(), model_.contact.kn,
                     clocks_through_now(), detector_->serialise(), strain_start_, write_hook(Stage::checkpoint));
  });
  last_checkpoint_wall_ = elapsed();
}

void Run::snapshot() {
  io::PairRecords pairs;
  const ParticleStore& s = state_.particles;
  const auto ps =
      pairs::evaluate_pairs(state_.le, s, domain_->pairs(),
                            pairs::matrix_pairs(state_.le, s, domain_->pairs(), model_, domain_->list().skin()),
                            model_);
  for (const auto& k : model_.forces) pairs.kind_names.push_back(k->name());
  pairs::visit_pair_forces(s, ps, state_.contacts, model_,
                           [&](std::size_t k, const pairs::PairState& p, const interactions::PairForceTorque& f) {
                             if (!p.counted_here(s.n_owned)) return;  // each pair once, on one rank
                             pairs.push_back(s.gid[p.i], s.gid[p.j], static_cast<std::int32_t>(k), f.fi,
                                             model_.forces[k]->normal_force(p, f), p.r);
                           });
  agreement_.run(Stage::output, [&] {
    if (root()) io::ensure_directory(paths_.dir + "/snapshots");
  });
  io::SnapshotData data;
  data.frame.strain = state_.le.strain();
  data.frame.shift = state_.le.shift();
  data.frame.time = state_.time;
  data.frame.shear_rate = rows_.empty() ? 0.0 : rows_.back().rate;
  data.frame.box = state_.le.box();
  data.frame.step = state_.step;
  data.particles = io::ParticleView::owned(s);
  data.pairs = &pairs;
  agreement_.run(Stage::output, [&] {
    io::write_snapshot(comm_, paths_.snapshot(clocks_.snapshot_index), data, write_hook(Stage::output));
  });
  ++clocks_.snapshot_index;
}

void Run::progress(bool force) {
  if (opt_.quiet || scene_.run.quiet || !root()) return;
  const double now = elapsed();
  if (!force && now - last_progress_wall_ < 2.0) return;
  last_progress_wall_ = now;
  const double done = run_strain(), total = scene_.shear.strain;
  const double eta_s = done > 0 ? (total - done) * now / done : 0.0;
  const char* state = detector_->arrested(0.0) ? "arrested" : "flowing";
  fmt::print("strain {:8.4f}/{:g}  rate {:10.4e}  eta_r {:9.3e}  {:8s}  step {:7d}  dt {:8.2e}  ETA {:6.0f} s\n",
             run_strain(), total, rows_.empty() ? 0.0 : rows_.back().rate, rows_.empty() ? 0.0 : rows_.back().eta_r,
             state, state_.step, clocks_.interval.mean_dt(), eta_s);
  std::fflush(stdout);
}

int Run::loop() {
  const double strain_end = scene_.shear.strain;
  // Output points: every step is clipped so that the predictor lands on the next point; a
  // Heun step's strain increment differs from the predictor's by O(dt^2), so a point is
  // either reached from below (the following steps close the gap to a millionth of the
  // interval) or passed by O(dt^2) when the rate grows within the step; the row records the
  // strain actually reached.
  const double tol = 1e-6 * scene_.output.data_interval;
  // Start-up (configuration, first rebuild, PETSc set-up), without the first row's output.
  timings_.startup = elapsed() - timings_.output;
  std::optional<FlowState> verdict;
  try {
    while (true) {
      mark_position();
      const double strain = run_strain();
      if (strain >= strain_end - tol) {
        verdict = FlowState::flowing;
        end_reason_ = "strain";
        break;
      }
      const double target = std::min(clocks_.next_output, strain_end);
      // Anything a rank throws in the step that no finer stage agreed on is agreed on here.
      const auto rep = agreement_.run(Stage::step, [&] { return integrator_->step(state_, drive_, target - strain); });
      mark_position();
      timings_.add(rep);
      clocks_.interval.add_step(rep.max_overlap, rep.dt, rep.cg_iterations);
      clocks_.since_adaptation.add_step(rep.max_overlap);
      adapt_stiffness_between_rows();
      detector_->record(state_.time, run_strain(), rep.rate_start, rep.max_speed);
      const double s_now = run_strain();
      if (s_now >= target - tol) {
        write_row();
        while (clocks_.next_output <= s_now + tol) clocks_.next_output += scene_.output.data_interval;
        if (clocks_.next_snapshot >= 0 && s_now >= clocks_.next_snapshot - tol) {
          snapshot();
          clocks_.next_snapshot += scene_.output.snapshot_interval;
        }
        const bool by_strain = clocks_.next_checkpoint >= 0 && s_now >= clocks_.next_checkpoint - tol;
        if (by_strain && s_now < strain_end - tol) {
          clocks_.next_checkpoint += scene_.output.checkpoint_interval;
          checkpoint();
        }
        if (target_error_reached()) {
          verdict = FlowState::flowing;
          end_reason_ = "target_error";
          break;
        }
      }
      // Wall-clock decisions are taken on rank 0 and broadcast: clocks differ between ranks,
      // and every rank must enter the same collective checkpoint.
      int wall[2] = {0, 0};
      if (root()) {
        wall[0] = scene_.output.checkpoint_wall_seconds > 0 &&
                  elapsed() - last_checkpoint_wall_ > scene_.output.checkpoint_wall_seconds;
        wall[1] = scene_.run.wall_limit > 0 && elapsed() > scene_.run.wall_limit;
      }
      MPI_Bcast(wall, 2, MPI_INT, 0, comm_);
      if (wall[1]) {
        checkpoint();
        if (root())
          fmt::print(stderr,
                     "jamflow run: wall-clock limit {} s reached at strain {:.6g}; restart with "
                     "`jamflow run --restart {}`\n",
                     scene_.run.wall_limit, run_strain(), paths_.dir);
        return kWallLimit;
      }
      if (wall[0]) checkpoint();
      if (drive_.control == Control::stress) {
        // The frictional fraction (a pair pass) is needed only to classify an arrest.
        if (detector_->arrested(0.0)) verdict = detector_->arrested(integrator_->observe(state_).frictional_fraction);
        if (verdict) {
          end_reason_ = "arrested";
          arrest_rule_ = detector_->arrest_rule();
          write_row();
          break;
        }
      }
      if (state_.time >= scene_.state.max_time) {
        verdict = FlowState::unyielded;  // strain did not complete within the time limit
        end_reason_ = "max_time";
        write_row();
        break;
      }
      progress(false);
    }
    progress(true);
    finish(*verdict);
  } catch (const AgreedFailure& e) {
    return fail_agreed(e);
  } catch (const dynamics::RunFailure& e) {  // thrown by every rank from reduced data
    return fail_agreed(AgreedFailure(-1, Stage::step, e.what()));
  } catch (const hydro::SolverError& e) {  // likewise (PETSc's converged reason is global)
    return fail_agreed(AgreedFailure(-1, Stage::solve, e.what()));
  } catch (const std::exception& e) {
    return fail_alone(e.what());
  }
  return kFinished;
}

bool Run::target_error_reached() const {
  if (drive_.control != Control::stress) return false;
  TargetError t;
  t.relative_error = scene_.statistics.target_error;
  t.min_strain = scene_.statistics.min_strain;
  t.transient = scene_.statistics.transient;
  t.blocks = scene_.statistics.blocks;
  return simulation::target_error_reached(rows_, t);
}

void Run::write_failure(const std::string& why, Stage stage, int rank) const {
  nlohmann::json j = {{"error", why},
                      {"stage", parallel::to_string(stage)},
                      {"strain", run_strain()},
                      {"step", state_.step},
                      {"time", state_.time}};
  if (rank >= 0) j["rank"] = rank;
  try {
    io::write_file_atomically(paths_.failure(), j.dump(2) + "\n");
  } catch (const std::exception&) {
    // The diagnosis is on stderr; failure.json is a courtesy (the disk may be full).
  }
}

int Run::fail_agreed(const AgreedFailure& e) {
  // Every rank knows the failure (the lowest failing rank's message): stop cleanly on all,
  // keep the last good checkpoint and say why, once.
  if (root()) {
    std::fprintf(stderr, "%s\n", agreement_.message(e.rank(), e.stage(), e.what()).c_str());
    write_failure(e.what(), e.stage(), e.rank());
  }
  return kFailed;
}

int Run::fail_alone(const std::string& why) {
  // Outside every stage (should not happen; an internal inconsistency): the others may wait
  // in a collective call, so record it here and stop every rank rather than hang.
  std::fprintf(stderr, "jamflow run: rank %d failed at strain %.6g, step %lld: %s\n", rank_, run_strain(), state_.step,
               why.c_str());
  write_failure(why, Stage::step, rank_);
  if (size_ > 1) MPI_Abort(comm_, kFailed);
  return kFailed;
}

nlohmann::json estimate_json(const Estimate& e) { return {{"mean", e.mean}, {"stderr", e.stderr}}; }

void Run::finish(FlowState state) {
  timings_.total = elapsed();
  if (scene_.output.snapshot_interval > 0) snapshot();
  const Configuration final_config = gather_configuration(comm_, state_.particles, state_.le);
  gather_rank_loads();
  agreement_.run(Stage::output, [&] {
    if (root()) write_outputs(state, final_config);
  });
  // Every rank returns only once the run's files exist (a caller may read them next, e.g. a
  // stress sweep continuing from final_configuration.dat in the same process).
  MPI_Barrier(comm_);
}

void Run::gather_rank_loads() {
  // Per rank: particles owned and ghosts at the end, the listed pairs and those cut by the
  // decomposition (a ghost partner: evaluated on both ranks), and this rank's seconds per phase.
  const auto& list = domain_->pairs();
  const std::size_t n_owned = state_.particles.n_owned;
  const auto cut = std::count_if(list.begin(), list.end(),
                                 [&](const neighbour::Pair& p) { return p.i >= n_owned || p.j >= n_owned; });
  const dynamics::PhaseSeconds& ph = timings_.phases;
  // The layout rank_loads_json reads (kFields values a rank).
  const std::vector<double> mine = {static_cast<double>(n_owned),
                                    static_cast<double>(state_.particles.n_ghost()),
                                    ph.assembly,
                                    ph.solve,
                                    ph.pairs,
                                    ph.stress,
                                    ph.halo,
                                    ph.neighbour,
                                    ph.local,
                                    static_cast<double>(list.size()),
                                    static_cast<double>(cut)};
  rank_loads_.assign(root() ? mine.size() * size_ : 0, 0.0);
  MPI_Gather(mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, rank_loads_.data(), static_cast<int>(mine.size()),
             MPI_DOUBLE, 0, comm_);
}

nlohmann::json Run::rank_loads_json() const {
  // Load imbalance = max / mean over ranks, of the owned particles, of the busy time (the
  // phases that scale with the particles a rank owns; it includes the waits inside them) and
  // of the local work (no communication inside: unequal values mean unequal loads or cores).
  constexpr std::size_t kFields = 11;
  nlohmann::json per_rank = nlohmann::json::array();
  double owned_max = 0, owned_sum = 0, busy_max = 0, busy_sum = 0, local_max = 0, local_sum = 0;
  for (int r = 0; r < size_; ++r) {
    const double* v = rank_loads_.data() + r * kFields;
    const double busy = v[2] + v[3] + v[4] + v[5] + v[6];
    per_rank.push_back({{"owned", v[0]},
                        {"ghosts", v[1]},
                        {"pairs", v[9]},
                        {"cut_pairs", v[10]},
                        {"seconds",
                         {{"assembly", v[2]},
                          {"solve", v[3]},
                          {"pairs", v[4]},
                          {"stress", v[5]},
                          {"halo", v[6]},
                          {"neighbour", v[7]},
                          {"local", v[8]}}}});
    owned_max = std::max(owned_max, v[0]);
    owned_sum += v[0];
    busy_max = std::max(busy_max, busy);
    busy_sum += busy;
    local_max = std::max(local_max, v[8]);
    local_sum += v[8];
  }
  auto max_over_mean = [this](double max, double sum) { return sum > 0 ? max * size_ / sum : 1.0; };
  return {{"per_rank", per_rank},
          {"imbalance",
           {{"owned", max_over_mean(owned_max, owned_sum)},
            {"busy", max_over_mean(busy_max, busy_sum)},
            {"local", max_over_mean(local_max, local_sum)}}}};
}

nlohmann::json Run::dt_limits_json() const {
  nlohmann::json j;
  for (std::size_t k = 0; k < timings_.limits.size(); ++k)
    j[dynamics::to_string(static_cast<dynamics::StepLimit>(k))] = timings_.limits[k];
  j["output_clipped"] = timings_.clipped;
  return j;
}

void Run::write_outputs(FlowState state, const Configuration& final_config) {
  write_lfdem_configuration(paths_.final_configuration(), final_config);
  const SteadyState ss = steady_state(rows_, scene_.statistics.transient, scene_.statistics.blocks);
  const double stress = drive_.control == Control::stress ? drive_.target : ss.eta_r.mean * ss.rate.mean;
  nlohmann::json j;
  j["state"] = to_string(state);
  j["stress"] = stress;
  j["shear_rate"] = estimate_json(ss.rate);
  j["eta_r"] = estimate_json(ss.eta_r);
  j["eta_r"]["stderr_correlated"] = ss.eta_r_stderr_correlated;
  j["N1"] = estimate_json(ss.N1);
  j["N2"] = estimate_json(ss.N2);
  j["pressure"] = estimate_json(ss.pressure);
  const std::vector<std::string> parts = pairs::contribution_names(model_);
  for (std::size_t c = 0; c < parts.size(); ++c)
    j["eta_contributions"][parts[c]] = estimate_json(c < ss.eta_parts.size() ? ss.eta_parts[c] : Estimate{});
  j["frictional_fraction"] = estimate_json(ss.frictional_fraction);
  j["contacts_per_particle"] = estimate_json(ss.contacts_per_particle);
  j["max_overlap"] = estimate_json(ss.max_overlap);
  j["statistics"] = {{"transient", scene_.statistics.transient},
                     {"blocks", ss.blocks},
                     {"rows", ss.rows_used},
                     {"strain_from", ss.strain_from},
                     {"strain_to", ss.strain_to},
                     {"decorrelation_strain", ss.decorrelation_strain},
                     // An arrested run has no steady flow: its averages describe the approach to arrest.
                     {"meaning", state == FlowState::flowing ? "steady state after the transient"
                                                             : "approach to arrest, not a steady state"}};
  j["end_reason"] = end_reason_;
  if (!arrest_rule_.empty()) j["arrest_rule"] = arrest_rule_;
  j["strain"] = run_strain();
  j["time"] = state_.time;
  j["steps"] = state_.step;
  j["wall_seconds"] = timings_.total;
  // What the whole run cost, over all its segments (null where an old checkpoint did not say).
  const bool cost_known = clocks_.earlier_segments >= 0 && clocks_.earlier_wall_seconds >= 0.0;
  j["wall_seconds_total"] = cost_known ? nlohmann::json(clocks_.earlier_wall_seconds + timings_.total)
                                       : nlohmann::json();
  j["segments"] = cost_known ? nlohmann::json(clocks_.earlier_segments + 1) : nlohmann::json();
  j["ranks"] = size_;
  j["kn_final"] = model_.contact.kn;
  j["scene"] = config::to_json(scene_);
  j["version"] = opt_.version;
  nlohmann::json t = {{"steps", timings_.steps},
                      {"cg_iterations", timings_.cg_iterations},
                      {"rebuilds", timings_.rebuilds},
                      {"rebalances", timings_.rebalances},
                      {"restructures", timings_.restructures},
                      {"preconditioner_fallbacks", solver_->mobility().preconditioner_fallbacks()},
                      {"dt_limits", dt_limits_json()},
                      {"seconds",
                       {{"total", timings_.total},
                        {"assembly", timings_.phases.assembly},
                        {"solve", timings_.phases.solve},
                        {"stress", timings_.phases.stress},
                        {"pairs", timings_.phases.pairs},
                        {"rebuild", timings_.phases.rebuild},
                        {"halo", timings_.phases.halo},
                        {"neighbour", timings_.phases.neighbour},
                        {"startup", timings_.startup},
                        {"output", timings_.output}}},
                      {"ranks", size_}};
  t.update(rank_loads_json());
  io::write_file_atomically(paths_.timings(), t.dump(2) + "\n");
  // summary.json last: its presence is what marks a run finished (the campaign runner and
  // `jamflow boundary` skip a point that has it, docs/output-formats.md), so a write that fails
  // before it (a full disk) leaves the point to be restarted, not counted done.
  io::write_file_atomically(paths_.summary(), j.dump(2) + "\n");
  if (!opt_.quiet && !scene_.run.quiet)
    fmt::print(
        "{}: stress {:g} sigma0, rate {:.4g} +- {:.2g}, eta_r {:.4g} +- {:.2g}, {} steps, {:.1f} s on {} rank(s)"
        " -> {}\n",
        to_string(state), stress, ss.rate.mean, ss.rate.stderr, ss.eta_r.mean, ss.eta_r.stderr, state_.step,
        timings_.total, size_, paths_.summary());
}

}  // namespace

int run_scene(MPI_Comm comm, const config::Scene& scene, const RunOptions& options) {
  Run run(comm, scene, options);
  return run.start_fresh();
}

int restart_run(MPI_Comm comm, const std::string& dir, const RunOptions& options) {
  const config::Scene scene = load_scene(dir + "/scene.toml", {}, options.extra_forces);
  RunOptions o = options;
  o.out_dir = dir;
  Run run(comm, scene, o);
  return run.start_from_checkpoint();
}

}  // namespace jamflow::simulation
