#pragma once
// Time integration of the inertialess dynamics (docs/method.md sections 7.1-7.2): explicit Euler or the
// predictor-corrector (Heun) scheme, adaptive step dt = disp_max / max(non-affine speed,
// contact sliding speed), dt <= disp_max / |rate|, strain and Lees-Edwards shift advanced
// consistently with the particle displacements.
#include <mpi.h>

#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include "jamflow/dynamics/domain.hpp"
#include "jamflow/dynamics/velocity_solver.hpp"
#include "jamflow/parallel/balance.hpp"

namespace jamflow::dynamics {

/// The evolving physical state (plain data; everything else is derived from it).
struct SimulationState {
  ParticleStore particles;
  LeesEdwards le{Box{1, 1, 1}};
  pairs::ContactBook contacts;
  double time = 0.0;
  long long step = 0;
  /// Step-size cap: the largest dt the last step's local-error estimate allows for the next
  /// one (Heun), or its bounded growth (Euler with implicit springs); infinite when nothing
  /// limits it. Checkpointed with the state so that a restart takes the same steps.
  double dt_error_cap = std::numeric_limits<double>::infinity();
};

/// Explicit Euler, or the predictor-corrector (Heun) step (docs/method.md section 7.1).
enum class StepMethod { heun, euler };

struct StepSettings {
  StepMethod method = StepMethod::heun;
  double disp_max = 1e-3;
  /// a; > 0: Heun's embedded error estimate (Heun minus Euler displacement) must stay
  /// below this, which keeps the step below the stability limit of stiff contacts.
  double error_tol = 0.0;
  double max_dt = 1.0;
  double overlap_limit = 0.3;  ///< a; a larger overlap stops the run (blow-up)
  /// a; the resistance matrix holds a (zero) block for every listed pair within the
  /// lubrication range plus this margin, and is restructured (same numbering) when a pair may
  /// have crossed it. <= 0 or >= the list skin: the skin (restructured at list rebuilds only).
  double matrix_margin = 0.0;
  /// Linearly implicit contact springs (docs/integrator.md, "Implicit contact springs"): the
  /// normal contact dashpots gain theta kn (theta the step-size cap), so that the normal
  /// springs' fast mode cannot go unstable.
  bool implicit_contacts = false;
};

/// Instantaneous observables of a configuration, reduced over ranks.
struct Observables {
  double max_overlap = 0.0;            ///< a, largest a_i + a_j - r over contacts
  double min_gap = 0.0;                ///< smallest reduced gap over listed pairs
  double contacts_per_particle = 0.0;  ///< 2 N_c / N
  double frictional_fraction = 0.0;    ///< frictional contacts / (contacts + pairs closer than 2 lambda)
};

/// Which rule of the step rule set dt (docs/integrator.md, "The step rule"): reported per
/// step so that a run's timings.json says where its steps went.
enum class StepLimit { displacement, sliding, advection, error, growth, max_dt, count };
const char* to_string(StepLimit limit);

/// Wall seconds per phase of a step (timings.json's "seconds", docs/output-formats.md), added
/// up over steps with +=.
struct PhaseSeconds {
  double assembly = 0.0, solve = 0.0, stress = 0.0, pairs = 0.0, rebuild = 0.0;
  double halo = 0.0;       ///< ghost position exchanges (per stage and in rebuilds)
  double neighbour = 0.0;  ///< neighbour search of the rebuilds (part of rebuild)
  /// This rank's work without communication (pair states, matrix blocks, forces).
  double local = 0.0;

  PhaseSeconds& operator+=(const PhaseSeconds& o) {
    assembly += o.assembly;
    solve += o.solve;
    stress += o.stress;
    pairs += o.pairs;
    rebuild += o.rebuild;
    halo += o.halo;
    neighbour += o.neighbour;
    local += o.local;
    return *this;
  }
};

struct StepReport {
  double dt = 0.0;
  double rate_start = 0.0;  ///< rate at the start of the step (the output rate)
  double d_strain = 0.0;
  int cg_iterations = 0;
  double shear_stress_start = 0.0;  ///< sigma_xy of the start configuration
  bool rebuilt = false;
  double max_overlap = 0.0;             ///< a, largest overlap after the step (global)
  PhaseSeconds seconds;                 ///< this rank's wall time per phase of the step
  bool rebalanced = false;              ///< the step ended with a repartition by measured speed
  bool restructured = false;            ///< the step ended with a new matrix structure (same list)
  StepLimit limit = StepLimit::max_dt;  ///< the rule that set this step's dt
  bool clipped = false;                 ///< dt shortened to hit an output point
  double max_speed = 0.0;               ///< largest non-affine (or sliding) speed at the step's start, a per time unit
};

/// The step a rule chose, and the step it would have chosen without an output time to hit.
struct StepSize {
  double dt = 0.0;
  double unclipped = 0.0;
  StepLimit limit = StepLimit::max_dt;  ///< the rule that set `unclipped`
  bool clipped = false;                 ///< shortened to land on an output point
  double max_speed = 0.0;               ///< max(|u_na|, |v_slide|) the displacement rule saw
};

class Integrator {
 public:
  Integrator(Domain& domain, VelocitySolver& solver, pairs::InteractionModel& model, StepSettings settings);

  /// Collective: rebuild ownership, ghosts, pairs and the matrix structure.
  RebuildReport rebuild(SimulationState& state, Repartition policy = Repartition::on_imbalance);
  /// Repartition by measured speed (decomposition.balance = "time"): every `interval` steps
  /// the ranks compare their local-work times and repartition when max/mean > `threshold`.
  void enable_time_balance(int interval, double threshold);
  /// The ranks agree on failure at the end of the pair evaluation and of each solve, and
  /// the solver after its local assembly (docs/architecture.md, "Failure protocol").
  void set_failure_agreement(parallel::FailureAgreement* a) {
    agreement_ = a;
    solver_.set_failure_agreement(a);
  }
  /// Start contacts for every touching pair of the current configuration (t = 0).
  void initialise_contacts(SimulationState& state);

  /// One step. `max_d_strain` > 0 caps the predicted strain increment (to hit output
  /// points); `breakdown`, if given, receives the stress of the start configuration.
  StepReport step(SimulationState& state, const ShearDrive& drive, double max_d_strain,
                  stress::StressBreakdown* breakdown = nullptr);

  /// Velocities (and, if asked, the stress breakdown) of the current configuration
  /// without moving it: the output evaluation.
  Motion evaluate(const SimulationState& state, const ShearDrive& drive, stress::StressBreakdown* breakdown);

  /// Observables of the current configuration (collective).
  Observables observe(const SimulationState& state) const;

  const pairs::InteractionModel& model() const { return model_; }

 private:
  Domain& domain_;
  VelocitySolver& solver_;
  pairs::InteractionModel& model_;
  StepSettings settings_;
  parallel::FailureAgreement* agreement_ = nullptr;
  std::vector<char> in_matrix_;
  std::vector<pairs::PairState> cached_pairs_;  ///< pair states of the current configuration
  bool cached_valid_ = false;
  double cached_kn_ = 0.0;
  /// theta of the implicit contact springs for the next step (0: explicit), from checkpointed state.
  double implicit_share(const SimulationState& state) const;
  std::optional<parallel::TimeBalancer> balancer_;

  /// What the stages of one step share: the start configuration X0 and its contacts.
  struct StepStart {
    std::vector<pairs::PairState> pairs;  ///< at X0, with the implicit share theta
    double theta = 0.0;                   ///< implicit spring share of this step (0: explicit)
    std::vector<Vec3> x;                  ///< owned positions
    std::vector<Vec3> normals;            ///< pair normals
    std::vector<Vec3> surface_velocity;   ///< contact sliding velocities of the first stage
    double strain = 0.0;
    pairs::ContactBook contacts;
  };
  /// Where a stage (predictor or corrector) moved the configuration.
  struct StageMove {
    std::vector<Vec3> displacement;  ///< owned particles, affine part included
    double d_strain = 0.0;
    std::vector<pairs::PairState> pairs;  ///< at the moved configuration (no implicit share)
  };

  // The stages of step(), in the order of docs/architecture.md, "The time step".
  /// 1. Pair states at X (the previous corrector's when still valid), implicit share added.
  std::vector<pairs::PairState> start_pairs(const SimulationState& state, double theta, StepReport& rep);
  /// 2-5. Assemble, right-hand sides, solve, stress control; collective NaN check.
  Motion velocities(const SimulationState& state, const std::vector<pairs::PairState>& p, const ShearDrive& drive,
                    stress::StressBreakdown* breakdown, StepReport& rep);
  StepStart remember_start(const SimulationState& state, std::vector<pairs::PairState> p0, const Motion& m0,
                           double theta) const;
  /// 6. dt from the rules (docs/integrator.md, "The step rule"), recorded in the report.
  StepSize step_size(const SimulationState& state, const StepStart& start, const Motion& m0, double max_d_strain,
                     StepReport& rep) const;
  /// 7. Predictor X' = X + (u + rate y e_x) dt, strain, ghosts, pair states, contacts.
  StageMove predict(SimulationState& state, const StepStart& start, const Motion& m0, double dt, StepReport& rep);
  /// 8. Steps 2-5 at X', with the predictor's preconditioner reused.
  Motion predicted_velocities(const SimulationState& state, const StageMove& predicted, double theta,
                              const ShearDrive& drive, StepReport& rep);
  /// 9. Corrector X = X0 + (D' + D'')/2, strain by the mean rate, contacts re-integrated.
  StageMove correct(SimulationState& state, const StepStart& start, const StageMove& predicted, const Motion& m0,
                    const Motion& m1, double dt, StepReport& rep);
  /// 10. Error estimate: the cap of the next step's dt (off when error_tol is 0).
  void control_error(SimulationState& state, const Motion& m0, const Motion& m1, const StepSize& size) const;
  /// Euler with implicit springs: the next step's cap is a bounded growth of this one's.
  bool euler_growth_capped() const;
  void cap_growth(SimulationState& state, const StepSize& size) const;
  /// Time, step count, displacement trackers and the overlap check of the step taken.
  void account_step(SimulationState& state, const StepStart& start, const StageMove& taken, double dt, StepReport& rep);
  /// 11. Rebuild (or repartition) if due, else restructure if due; keep the final pair states.
  void end_step(SimulationState& state, StageMove&& taken, StepReport& rep);
  /// New positions of the owned particles: x0 + displacement, wrapped; strain; then the ghosts.
  void move_to(SimulationState& state, const StepStart& start, const StageMove& move, StepReport& rep);
  /// Pair states at the moved configuration; contacts advanced from the start's.
  std::vector<pairs::PairState> moved_pairs(SimulationState& state, const StepStart& start,
                                            const std::vector<Vec3>& surface_velocity, double dt,
                                            StepReport& rep) const;
  neighbour::DisplacementTracker structure_tracker_;  ///< motion since the matrix structure was drawn
  double structure_range_ = 0.0;                      ///< largest lubrication range (global)

  double matrix_margin() const;
  /// Matrix pairs for the current configuration and list; the structure handed to the solver.
  void draw_structure(SimulationState& state, bool renumbered);
  /// Collective: whether a pair may have entered lubrication range from outside the structure.
  bool structure_exhausted() const;

  /// Collective when a balancer is set: record the step's local work; true if the ranks
  /// should repartition now (the new shares are then set on the domain).
  bool rebalance_due(double local_seconds, std::size_t n_owned);
  std::vector<pairs::PairState> pair_states(const SimulationState& state) const;
  double check_overlaps(const std::vector<pairs::PairState>& p) const;
  StepSize choose_dt(const SimulationState& state, const Motion& m, const std::vector<pairs::PairState>& p,
                     const std::vector<Vec3>& v_surface, double max_d_strain) const;
  /// Collective: the embedded error estimate of a Heun step (a).
  double local_error(const SimulationState& state, const Motion& m0, const Motion& m1, double dt) const;
};

}  // namespace jamflow::dynamics
