#include "jamflow/dynamics/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace jamflow::dynamics {

namespace {

/// Displacement of each owned particle over dt: non-affine plus affine velocity at the
/// (unwrapped) height y_eff.
Vec3 displacement(const Vec3& u, double rate, double y_eff, double dt) { return (u + Vec3{rate * y_eff, 0, 0}) * dt; }

/// The first owned particle whose velocity is not finite, described; "" if none.
std::string non_finite_velocity(const Motion& m, const ParticleStore& s) {
  for (std::size_t i = 0; i < s.n_owned; ++i)
    if (!std::isfinite(m.u[i].x + m.u[i].y + m.u[i].z + m.w[i].x + m.w[i].y + m.w[i].z))
      return "velocity solve: the velocity of particle " + std::to_string(s.gid[i]) + " is not finite";
  return {};
}

/// Outside a stage agreement: collective, so that every rank throws together (a lone throw
/// would leave the others waiting in the next collective call).
void check_finite(MPI_Comm comm, const Motion& m, const ParticleStore& s) {
  const std::string why = non_finite_velocity(m, s);
  int bad = why.empty() ? 0 : 1, any = 0;
  MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, comm);
  if (any) throw RunFailure(why.empty() ? "velocity solve produced NaN/Inf velocities on another rank" : why);
}

std::vector<Vec3> surface_velocities(const std::vector<pairs::PairState>& p, const ParticleStore& s, const Motion& m) {
  std::vector<Vec3> v(p.size());
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p[k].contact) v[k] = pairs::contact_surface_velocity(p[k], s, m.u, m.w, m.rate);
  return v;
}

/// The corrector solves with the predictor's preconditioner (docs/solver.md,
/// "Preconditioner lag"), also when the solve throws.
class PredictorPreconditioner {
 public:
  explicit PredictorPreconditioner(hydro::MobilitySolver& solver) : solver_(solver) {
    solver_.reuse_preconditioner(true);
  }
  ~PredictorPreconditioner() { solver_.reuse_preconditioner(false); }
  PredictorPreconditioner(const PredictorPreconditioner&) = delete;
  PredictorPreconditioner& operator=(const PredictorPreconditioner&) = delete;

 private:
  hydro::MobilitySolver& solver_;
};

}  // namespace

Integrator::Integrator(Domain& d, VelocitySolver& s, pairs::InteractionModel& m, StepSettings st)
    : domain_(d), solver_(s), model_(m), settings_(st) {}

double Integrator::implicit_share(const SimulationState& st) const {
  // docs/integrator.md, "Implicit contact springs": theta is this step's cap (Heun: the error
  // controller's; Euler: the growth cap), which bounds the step taken (theta >= dt) and is part
  // of the checkpoint; without a cap (the first step) the step is explicit.
  if (!settings_.implicit_contacts || !std::isfinite(st.dt_error_cap)) return 0.0;
  return st.dt_error_cap;
}

RebuildReport Integrator::rebuild(SimulationState& st, Repartition policy) {
  const double t0 = MPI_Wtime();
  cached_valid_ = false;
  RebuildReport r = domain_.rebuild(
      st.le, st.particles, st.contacts, [this](double a, double b) { return model_.pair_range(a, b); }, policy);
  if (!(structure_range_ > 0.0)) {  // the radii never change: the largest is found once
    double a_max = 0.0;
    for (std::size_t i = 0; i < st.particles.size(); ++i) a_max = std::max(a_max, st.particles.radius[i]);
    MPI_Allreduce(MPI_IN_PLACE, &a_max, 1, MPI_DOUBLE, MPI_MAX, domain_.comm());
    structure_range_ = model_.lubrication_range(a_max, a_max);
  }
  draw_structure(st, true);
  r.seconds_neighbour = MPI_Wtime() - t0 - r.seconds_halo;
  return r;
}

double Integrator::matrix_margin() const {
  const double skin = domain_.list().skin();
  return settings_.matrix_margin > 0.0 ? std::min(settings_.matrix_margin, skin) : skin;
}

void Integrator::draw_structure(SimulationState& st, bool renumbered) {
  in_matrix_ = pairs::matrix_pairs(st.le, st.particles, domain_.pairs(), model_, matrix_margin());
  solver_.set_structure(domain_, st.particles, in_matrix_, renumbered);
  structure_tracker_.reset(st.particles.n_owned);
}

bool Integrator::structure_exhausted() const {
  const double margin = matrix_margin();
  if (margin >= domain_.list().skin()) return false;  // the list rebuild comes first
  // Slack: one step changes a separation by at most (2 + range) disp_max (each particle moves
  // <= disp_max non-affinely, and the strain of a step is <= disp_max); twice that.
  const double slack = 2.0 * (2.0 + structure_range_ + margin) * settings_.disp_max;
  return neighbour::shell_exhausted(structure_tracker_.global_max_displacement(domain_.comm()),
                                    structure_tracker_.abs_strain(), structure_range_, margin, slack);
}

std::vector<pairs::PairState> Integrator::pair_states(const SimulationState& st) const {
  return pairs::evaluate_pairs(st.le, st.particles, domain_.pairs(), in_matrix_, model_);
}

void Integrator::initialise_contacts(SimulationState& st) {
  const auto p = pair_states(st);
  const pairs::ContactBook none;
  pairs::update_contacts(p, st.particles, {}, {}, 0.0, none, st.contacts, model_);
}

void Integrator::enable_time_balance(int interval, double threshold) {
  balancer_.emplace(domain_.comm(), interval, threshold);
}

bool Integrator::rebalance_due(double local_seconds, std::size_t n_owned) {
  if (!balancer_) return false;
  balancer_->record(local_seconds, static_cast<double>(n_owned));
  std::vector<double> shares = balancer_->check();  // collective every interval-th step
  if (shares.empty()) return false;
  domain_.set_shares(std::move(shares));
  return true;
}

const char* to_string(StepLimit limit) {
  switch (limit) {
    case StepLimit::displacement: return "displacement";
    case StepLimit::sliding: return "sliding";
    case StepLimit::advection: return "advection";
    case StepLimit::error: return "error";
    case StepLimit::growth: return "growth";
    case StepLimit::max_dt: return "max_dt";
    case StepLimit::count: break;
  }
  return "unknown";
}

StepSize Integrator::choose_dt(const SimulationState& st, const Motion& m, const std::vector<pairs::PairState>& p,
                               const std::vector<Vec3>& vs, double max_d_strain) const {
  double local[2] = {0.0, 0.0}, global[2] = {0.0, 0.0};
  for (std::size_t i = 0; i < st.particles.n_owned; ++i) local[0] = std::max(local[0], norm(m.u[i]));
  if (model_.contact.mu > 0.0)
    for (std::size_t k = 0; k < p.size(); ++k)
      if (p[k].contact) local[1] = std::max(local[1], norm(vs[k]));
  MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_MAX, domain_.comm());
  const double rate = std::abs(m.rate);
  // docs/integrator.md "The step rule": dt = disp_max / max(|u_na|, |v_slide|); no particle
  // advected by more than disp_max in strain: dt <= disp_max / |rate|; the error cap; max_dt.
  StepSize size{settings_.max_dt, settings_.max_dt, StepLimit::max_dt, false};
  auto bound = [&size](double dt, StepLimit why) {
    if (dt < size.unclipped) {
      size.dt = size.unclipped = dt;
      size.limit = why;
    }
  };
  const double speed = std::max(global[0], global[1]);
  size.max_speed = speed;
  if (speed > 0.0)
    bound(settings_.disp_max / speed, global[1] > global[0] ? StepLimit::sliding : StepLimit::displacement);
  if (rate > 0.0) bound(settings_.disp_max / rate, StepLimit::advection);
  if (settings_.method == StepMethod::heun && settings_.error_tol > 0.0) bound(st.dt_error_cap, StepLimit::error);
  if (euler_growth_capped()) bound(st.dt_error_cap, StepLimit::growth);
  if (max_d_strain > 0.0 && m.rate > 0.0 && m.rate * size.dt > max_d_strain) {
    size.dt = max_d_strain / m.rate;
    size.clipped = true;
  }
  return size;
}

StepReport Integrator::step(SimulationState& st, const ShearDrive& drive, double max_d_strain,
                            stress::StressBreakdown* breakdown) {
  // docs/architecture.md, "The time step": the numbers are its steps.
  StepReport rep;
  const double theta = implicit_share(st);
  std::vector<pairs::PairState> p0 = start_pairs(st, theta, rep);  // 1
  const Motion m0 = velocities(st, p0, drive, breakdown, rep);     // 2-5
  rep.rate_start = m0.rate;
  rep.shear_stress_start = m0.shear_stress;
  const StepStart start = remember_start(st, std::move(p0), m0, theta);
  const StepSize size = step_size(st, start, m0, max_d_strain, rep);  // 6
  StageMove taken = predict(st, start, m0, size.dt, rep);             // 7
  if (settings_.method == StepMethod::heun) {
    const Motion m1 = predicted_velocities(st, taken, theta, drive, rep);  // 8
    taken = correct(st, start, taken, m0, m1, size.dt, rep);               // 9
    control_error(st, m0, m1, size);                                       // 10
  } else if (euler_growth_capped()) {
    cap_growth(st, size);
  }
  account_step(st, start, taken, size.dt, rep);
  end_step(st, std::move(taken), rep);  // 11
  return rep;
}

std::vector<pairs::PairState> Integrator::start_pairs(const SimulationState& st, double theta, StepReport& rep) {
  const double tp = MPI_Wtime();
  // The corrector's final pair states of the previous step describe this configuration,
  // unless a rebuild (new list) or an outside change happened since.
  // (Contact blocks depend on kn through the dashpot, so a stiffness change invalidates.)
  const bool cache_ok = cached_valid_ && cached_kn_ == model_.contact.kn;
  // Failures on one rank are agreed on by all (docs/architecture.md, "Failure protocol").
  auto p0 = parallel::guarded(agreement_, parallel::Stage::pairs,
                              [&] { return cache_ok ? std::move(cached_pairs_) : pair_states(st); });
  pairs::add_implicit_spring_share(p0, model_, theta);
  cached_valid_ = false;
  rep.seconds.pairs += MPI_Wtime() - tp;
  return p0;
}

Motion Integrator::velocities(const SimulationState& st, const std::vector<pairs::PairState>& p,
                              const ShearDrive& drive, stress::StressBreakdown* breakdown, StepReport& rep) {
  // With an agreement the check is local, inside the stage: the line names the rank whose
  // velocities are not finite (every rank alike after a solve that spread a NaN: no rank).
  const Motion m = parallel::guarded(agreement_, parallel::Stage::solve, [&] {
    Motion r = solver_.solve(domain_, st.particles, p, st.contacts, model_, drive, st.le.box().volume(), breakdown);
    if (agreement_ == nullptr) return r;
    if (agreement_->inject_nan(parallel::Stage::solve) && !r.u.empty())
      r.u[0].x = std::numeric_limits<double>::quiet_NaN();  // test-only (fault_injection.hpp)
    if (const std::string why = non_finite_velocity(r, st.particles); !why.empty()) throw RunFailure(why);
    return r;
  });
  if (agreement_ == nullptr) check_finite(domain_.comm(), m, st.particles);
  rep.cg_iterations += m.cg_iterations;
  rep.seconds.assembly += m.seconds_assembly;
  rep.seconds.local += m.seconds_local;
  rep.seconds.solve += m.seconds_solve;
  rep.seconds.stress += m.seconds_stress;
  return m;
}

Integrator::StepStart Integrator::remember_start(const SimulationState& st, std::vector<pairs::PairState> p0,
                                                 const Motion& m0, double theta) const {
  const ParticleStore& s = st.particles;
  StepStart start;
  start.surface_velocity = surface_velocities(p0, s, m0);
  start.normals.resize(p0.size());
  for (std::size_t k = 0; k < p0.size(); ++k) start.normals[k] = p0[k].n;
  start.x.assign(s.position.begin(), s.position.begin() + static_cast<std::ptrdiff_t>(s.n_owned));
  start.strain = st.le.strain();
  start.contacts = st.contacts;
  start.theta = theta;
  start.pairs = std::move(p0);
  return start;
}

StepSize Integrator::step_size(const SimulationState& st, const StepStart& start, const Motion& m0, double max_d_strain,
                               StepReport& rep) const {
  const StepSize size = choose_dt(st, m0, start.pairs, start.surface_velocity, max_d_strain);
  rep.dt = size.dt;
  rep.limit = size.limit;
  rep.clipped = size.clipped;
  rep.max_speed = size.max_speed;
  return size;
}

void Integrator::move_to(SimulationState& st, const StepStart& start, const StageMove& move, StepReport& rep) {
  ParticleStore& s = st.particles;
  for (std::size_t i = 0; i < s.n_owned; ++i) {
    s.position[i] = start.x[i] + move.displacement[i];
    st.le.wrap(s.position[i]);
  }
  st.le.set_strain(start.strain + move.d_strain);
  const double tp = MPI_Wtime();
  domain_.forward(s.position);
  rep.seconds.halo += MPI_Wtime() - tp;
}

std::vector<pairs::PairState> Integrator::moved_pairs(SimulationState& st, const StepStart& start,
                                                      const std::vector<Vec3>& surface_velocity, double dt,
                                                      StepReport& rep) const {
  // Contact stretches are integrated from the start of the step with the stage's surface
  // velocity (docs/integrator.md).
  const double tp = MPI_Wtime();
  auto p = pair_states(st);
  pairs::update_contacts(p, st.particles, start.normals, surface_velocity, dt, start.contacts, st.contacts, model_);
  rep.seconds.pairs += MPI_Wtime() - tp;
  return p;
}

Integrator::StageMove Integrator::predict(SimulationState& st, const StepStart& start, const Motion& m0, double dt,
                                          StepReport& rep) {
  // Predictor (or the Euler step): X' = X + U(X) dt.
  StageMove p;
  p.displacement.resize(st.particles.n_owned);
  for (std::size_t i = 0; i < st.particles.n_owned; ++i)
    p.displacement[i] = displacement(m0.u[i], m0.rate, start.x[i].y, dt);
  p.d_strain = m0.rate * dt;
  move_to(st, start, p, rep);
  p.pairs = moved_pairs(st, start, start.surface_velocity, dt, rep);
  return p;
}

Motion Integrator::predicted_velocities(const SimulationState& st, const StageMove& predicted, double theta,
                                        const ShearDrive& drive, StepReport& rep) {
  // The pair states stay without the implicit share (the next step's theta differs, and the
  // corrector's are cached); the solve sees a copy with it.
  std::vector<pairs::PairState> shared;
  const std::vector<pairs::PairState>* p = &predicted.pairs;
  if (theta > 0.0) {
    shared = predicted.pairs;
    pairs::add_implicit_spring_share(shared, model_, theta);
    p = &shared;
  }
  const PredictorPreconditioner reuse(solver_.mobility());
  return velocities(st, *p, drive, nullptr, rep);
}

Integrator::StageMove Integrator::correct(SimulationState& st, const StepStart& start, const StageMove& predicted,
                                          const Motion& m0, const Motion& m1, double dt, StepReport& rep) {
  // Corrector: X = X0 + (D0 + D1)/2 with the affine velocity of D1 taken at the unwrapped
  // predicted height, so that wrapping between the stages cannot enter.
  const std::vector<Vec3> vs1 = surface_velocities(predicted.pairs, st.particles, m1);
  StageMove c;
  c.displacement.resize(st.particles.n_owned);
  for (std::size_t i = 0; i < st.particles.n_owned; ++i) {
    const Vec3 d1 = displacement(m1.u[i], m1.rate, start.x[i].y + predicted.displacement[i].y, dt);
    c.displacement[i] = 0.5 * (predicted.displacement[i] + d1);
  }
  c.d_strain = 0.5 * (m0.rate + m1.rate) * dt;
  move_to(st, start, c, rep);
  std::vector<Vec3> vs_avg(vs1.size());
  for (std::size_t k = 0; k < vs1.size(); ++k) vs_avg[k] = 0.5 * (start.surface_velocity[k] + vs1[k]);
  c.pairs = moved_pairs(st, start, vs_avg, dt, rep);
  return c;
}

void Integrator::control_error(SimulationState& st, const Motion& m0, const Motion& m1, const StepSize& size) const {
  if (!(settings_.error_tol > 0.0)) return;  // off: no estimate, no reduction
  const double dt = size.dt;
  const double error = local_error(st, m0, m1, dt);
  // Elementary controller for a second-order pair (Hairer, Norsett & Wanner I, II.4):
  // dt_next = dt * 0.9 sqrt(tol / err), at least 0.2 dt and at most twice the step the
  // rules chose before an output time shortened it (err ~ dt^2 makes the prediction
  // of a shortened step as good as any; growth from it is not limited by its length).
  const double factor = error > 0.0 ? 0.9 * std::sqrt(settings_.error_tol / error) : 2.0;
  st.dt_error_cap = std::clamp(dt * factor, 0.2 * dt, 2.0 * size.unclipped);
}

bool Integrator::euler_growth_capped() const {
  return settings_.method == StepMethod::euler && settings_.implicit_contacts;
}

void Integrator::cap_growth(SimulationState& st, const StepSize& size) const {
  // docs/integrator.md, "Implicit contact springs", Euler: the next step may grow by at most
  // kEulerGrowth over this one's, so theta = this cap bounds it. Output clipping does not
  // shrink the cap (the rules' own step, `unclipped`, is the base).
  constexpr double kEulerGrowth = 1.25;
  st.dt_error_cap = kEulerGrowth * size.unclipped;
}

void Integrator::account_step(SimulationState& st, const StepStart& start, const StageMove& taken, double dt,
                              StepReport& rep) {
  rep.d_strain = taken.d_strain;
  st.time += dt;
  ++st.step;
  // Non-affine displacement since the list build bounds how far pairs moved.
  auto& tracker = domain_.tracker();
  for (std::size_t i = 0; i < st.particles.n_owned; ++i) {
    const Vec3 nonaffine = taken.displacement[i] - Vec3{taken.d_strain * start.x[i].y, 0.0, 0.0};
    tracker.add(i, nonaffine);
    structure_tracker_.add(i, nonaffine);
  }
  tracker.add_strain(taken.d_strain);
  structure_tracker_.add_strain(taken.d_strain);
  rep.max_overlap = check_overlaps(taken.pairs);
  rep.seconds.local += rep.seconds.pairs;
}

void Integrator::end_step(SimulationState& st, StageMove&& taken, StepReport& rep) {
  const bool rebalance = rebalance_due(rep.seconds.local, st.particles.n_owned);
  if (rebalance || domain_.needs_rebuild()) {
    const double tr = MPI_Wtime();
    const RebuildReport rr = rebuild(st, rebalance ? Repartition::always : Repartition::on_imbalance);
    rep.rebuilt = true;
    rep.rebalanced = rebalance;
    rep.seconds.rebuild = MPI_Wtime() - tr;
    rep.seconds.halo += rr.seconds_halo;
    rep.seconds.neighbour += rr.seconds_neighbour;
    return;
  }
  if (structure_exhausted()) {
    const double tr = MPI_Wtime();
    draw_structure(st, false);  // the pair states stay valid: same list, same numbering
    rep.restructured = true;
    rep.seconds.rebuild = MPI_Wtime() - tr;
  }
  if (settings_.method == StepMethod::heun) {  // the corrector's states describe the new X
    cached_pairs_ = std::move(taken.pairs);
    cached_valid_ = true;
    cached_kn_ = model_.contact.kn;
  }
}

double Integrator::local_error(const SimulationState& st, const Motion& m0, const Motion& m1, double dt) const {
  // Heun minus Euler displacement, D1/2 - D0/2 = (U1 - U0) dt / 2 (docs/method.md section 7.1). The affine
  // part differs by (rate1 - rate0) y dt / 2; what moves pairs is its difference across a
  // pair, taken over the largest centre distance of touching spheres, 2 a_max.
  const ParticleStore& s = st.particles;
  double local[2] = {0.0, 0.0}, global[2];
  for (std::size_t i = 0; i < s.n_owned; ++i) {
    local[0] = std::max(local[0], norm(m1.u[i] - m0.u[i]));
    local[1] = std::max(local[1], s.radius[i]);
  }
  MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_MAX, domain_.comm());
  return 0.5 * dt * std::max(global[0], 2.0 * global[1] * std::abs(m1.rate - m0.rate));
}

double Integrator::check_overlaps(const std::vector<pairs::PairState>& p) const {
  double local = 0.0, global = 0.0;
  for (const auto& q : p)
    if (q.contact) local = std::max(local, -q.gap);
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_MAX, domain_.comm());
  if (global > settings_.overlap_limit) {
    std::ostringstream msg;
    msg << "overlap blow-up: largest overlap " << global << " a exceeds " << settings_.overlap_limit
        << " a (contacts too soft for this stress: raise contact.kn or use contact.stiffness = \"adaptive\", "
        << "or lower integrator.disp_max)";
    throw RunFailure(msg.str());
  }
  return global;
}

Motion Integrator::evaluate(const SimulationState& st, const ShearDrive& drive, stress::StressBreakdown* breakdown) {
  auto p = pair_states(st);
  // The output sees the dynamics' own force balance, implicit share included.
  pairs::add_implicit_spring_share(p, model_, implicit_share(st));
  Motion m = solver_.solve(domain_, st.particles, p, st.contacts, model_, drive, st.le.box().volume(), breakdown);
  check_finite(domain_.comm(), m, st.particles);
  return m;
}

Observables Integrator::observe(const SimulationState& st) const {
  const auto p = pair_states(st);
  const ParticleStore& s = st.particles;
  // Pairs "in contact" in the two-state picture of Wyart & Cates: touching (frictional
  // when mu > 0) or held apart by the repulsive layer, surface gap below twice the Debye
  // length. f = frictional / (touching + near), so f ~ 0 when repulsion keeps particles
  // apart and f -> 1 when the load pushes them into contact (docs/flow-states.md).
  const double near_gap = 2.0 * model_.debye_length;
  double local_max[2] = {0.0, -1e300}, global_max[2];
  double local_sum[3] = {0.0, 0.0, 0.0}, global_sum[3];
  for (const auto& q : p) {
    local_max[1] = std::max(local_max[1], -q.h);  // max of -h = -(min h)
    if (q.contact) local_max[0] = std::max(local_max[0], -q.gap);
    if (q.i >= s.n_owned) continue;  // count each pair once: on the owner of i
    if (q.contact) {
      local_sum[0] += 1.0;
      const auto* h = st.contacts.find({s.gid[q.i], s.gid[q.j]});
      if (h && (h->state == interactions::ContactState::sticking || h->state == interactions::ContactState::sliding))
        local_sum[1] += 1.0;
    } else if (q.gap < near_gap) {
      local_sum[2] += 1.0;
    }
  }
  MPI_Allreduce(local_max, global_max, 2, MPI_DOUBLE, MPI_MAX, domain_.comm());
  MPI_Allreduce(local_sum, global_sum, 3, MPI_DOUBLE, MPI_SUM, domain_.comm());
  Observables o;
  o.max_overlap = global_max[0];
  o.min_gap = -global_max[1];
  const double n = static_cast<double>(domain_.global_particles());
  o.contacts_per_particle = n > 0 ? 2.0 * global_sum[0] / n : 0.0;
  const double close = global_sum[0] + global_sum[2];
  o.frictional_fraction = close > 0 ? global_sum[1] / close : 0.0;
  return o;
}

}  // namespace jamflow::dynamics
