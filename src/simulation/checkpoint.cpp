#include "jamflow/simulation/checkpoint.hpp"

#include <cmath>
#include <string>

#include "jamflow/input_error.hpp"
#include "jamflow/io/h5_file.hpp"
#include "jamflow/particles/plausibility.hpp"

namespace jamflow::simulation {

namespace {
std::vector<std::int64_t> owned_gids(const ParticleStore& s) {
  return {s.gid.begin(), s.gid.begin() + static_cast<std::ptrdiff_t>(s.n_owned)};
}
std::vector<double> flatten(const std::vector<Vec3>& v, std::size_t n) {
  std::vector<double> out;
  out.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(v[i].x);
    out.push_back(v[i].y);
    out.push_back(v[i].z);
  }
  return out;
}

[[noreturn]] void refuse(const std::string& path, const std::string& what) {
  throw InputError("checkpoint '" + path + "': " + what);
}

/// The datasets must agree with each other: 3 coordinates per radius, a key pair, a stretch
/// and a state per contact (the loops of read_checkpoint index them on that assumption).
void check_lengths(const std::string& path, std::size_t n_radius, std::size_t n_position, std::size_t n_keys,
                   std::size_t n_xi, std::size_t n_state) {
  if (n_position != 3 * n_radius)
    refuse(path, "dataset /particles/position holds " + std::to_string(n_position) + " values, expected 3 x " +
                     std::to_string(n_radius) + " (one row per entry of /particles/radius)");
  if (n_keys != 2 * n_state || n_xi != 3 * n_state)
    refuse(path, "datasets /contacts/gids, /contacts/xi_t, /contacts/state disagree (" + std::to_string(n_keys) + ", " +
                     std::to_string(n_xi) + ", " + std::to_string(n_state) + " values; expected 2:3:1)");
}

/// Contacts name particles of this checkpoint, once each (lo < hi), in a known state.
void check_contacts(const std::string& path, const Checkpoint& c) {
  const auto n = static_cast<GlobalId>(c.configuration.size());
  for (std::size_t k = 0; k < c.contacts.size(); ++k) {
    const auto& r = c.contacts[k];
    if (!(r.lo >= 0 && r.lo < r.hi && r.hi < n))
      refuse(path, "dataset /contacts/gids row " + std::to_string(k) + ": pair (" + std::to_string(r.lo) + ", " +
                       std::to_string(r.hi) + ") is not two particles of 0.." + std::to_string(n - 1));
    if (r.state < 0 || r.state > 3)
      refuse(path, "dataset /contacts/state row " + std::to_string(k) + ": state " + std::to_string(r.state) +
                       " is not one of 0..3");
    for (int d = 0; d < 3; ++d)
      if (!std::isfinite(r.xi_t[d])) refuse(path, "dataset /contacts/xi_t row " + std::to_string(k) + " is not finite");
  }
}

/// Scalars the run continues from: a NaN time or stiffness would only fail later, unexplained.
void check_scalars(const std::string& path, const Checkpoint& c) {
  auto finite = [&](const char* name, double v) {
    if (!std::isfinite(v))
      refuse(path, std::string("attribute ") + name + " = " + std::to_string(v) + " is not finite");
  };
  finite("strain", c.configuration.strain);
  finite("strain_start", c.strain_start);
  finite("time", c.time);
  finite("next_output", c.clocks.next_output);
  finite("next_snapshot", c.clocks.next_snapshot);
  finite("next_checkpoint", c.clocks.next_checkpoint);
  finite("adaptation_max_overlap", c.clocks.since_adaptation.max_overlap);
  finite("wall_seconds", c.clocks.earlier_wall_seconds);
  if (!(std::isfinite(c.kn) && c.kn > 0.0)) refuse(path, "attribute kn = " + std::to_string(c.kn) + " is not > 0");
  if (c.ranks < 1) refuse(path, "attribute ranks = " + std::to_string(c.ranks) + " is not >= 1");
  if (c.step < 0 || c.clocks.snapshot_index < 0 || c.clocks.interval.steps < 0 || c.clocks.since_adaptation.steps < 0)
    refuse(path, "attribute step, snapshot_index, interval_steps or adaptation_steps is negative");
  for (std::size_t k = 0; k < c.owners.size(); ++k)
    if (c.owners[k] < 0 || c.owners[k] >= c.ranks)
      refuse(path, "dataset /decomposition/owners row " + std::to_string(k) + ": rank " + std::to_string(c.owners[k]) +
                       " is not one of 0.." + std::to_string(c.ranks - 1));
}

}  // namespace

void write_checkpoint(MPI_Comm comm, const std::string& path, const dynamics::SimulationState& st,
                      const parallel::ColumnDecomposition& dec, double kn, const Clocks& clocks,
                      const std::vector<double>& flow_state, double strain_start, std::function<void()> before_write) {
  const ParticleStore& s = st.particles;
  const bool root = dec.rank() == 0;
  io::H5Writer w(comm, path, std::move(before_write));
  const auto recs = st.contacts.owned_records(s);
  // Room for the data twice over and the metadata (about 8 kB), checked before writing.
  std::uint64_t n_local[2] = {s.n_owned, recs.size()}, n_all[2] = {0, 0};
  MPI_Allreduce(n_local, n_all, 2, MPI_UINT64_T, MPI_SUM, comm);
  w.check_room(2 * (32 * n_all[0] + 48 * n_all[1] + 8 * (dec.owners().size() + flow_state.size())) + 16384);
  const auto gids = owned_gids(s);
  w.write_rows_by_gid("/particles/position", gids, flatten(s.position, s.n_owned).data(), 3);
  w.write_rows_by_gid("/particles/radius", gids, s.radius.data(), 1);
  // Contacts: each once, from the rank owning the lower gid (recs).
  std::vector<std::int64_t> keys;
  std::vector<double> xi;
  std::vector<std::int32_t> state;
  for (const auto& r : recs) {
    keys.push_back(r.lo);
    keys.push_back(r.hi);
    xi.push_back(r.xi_t.x);
    xi.push_back(r.xi_t.y);
    xi.push_back(r.xi_t.z);
    state.push_back(r.state);
  }
  w.write_concat("/contacts/gids", keys.data(), recs.size(), 2);
  w.write_concat("/contacts/xi_t", xi.data(), recs.size(), 3);
  w.write_concat("/contacts/state", state.data(), recs.size(), 1);
  std::vector<std::int64_t> owners(dec.owners().begin(), dec.owners().end());
  w.write_concat("/decomposition/owners", owners.data(), root ? owners.size() : 0, 1);
  w.write_concat("/flow_state", flow_state.data(), root ? flow_state.size() : 0, 1);
  const Box& b = st.le.box();
  w.attribute("lx", b.lx);
  w.attribute("ly", b.ly);
  w.attribute("lz", b.lz);
  w.attribute("strain", st.le.strain());
  w.attribute("strain_start", strain_start);
  w.attribute("time", st.time);
  w.attribute("step", static_cast<std::int64_t>(st.step));
  w.attribute("kn", kn);
  w.attribute("dt_error_cap", st.dt_error_cap);
  w.attribute("ranks", static_cast<std::int64_t>(dec.size()));
  w.attribute("next_output", clocks.next_output);
  w.attribute("next_snapshot", clocks.next_snapshot);
  w.attribute("next_checkpoint", clocks.next_checkpoint);
  w.attribute("snapshot_index", static_cast<std::int64_t>(clocks.snapshot_index));
  w.attribute("interval_max_overlap", clocks.interval.max_overlap);
  w.attribute("interval_dt_sum", clocks.interval.dt_sum);
  w.attribute("interval_steps", static_cast<std::int64_t>(clocks.interval.steps));
  w.attribute("interval_cg", static_cast<std::int64_t>(clocks.interval.cg));
  w.attribute("adaptation_max_overlap", clocks.since_adaptation.max_overlap);
  w.attribute("adaptation_steps", static_cast<std::int64_t>(clocks.since_adaptation.steps));
  w.attribute("wall_seconds", clocks.earlier_wall_seconds);
  w.attribute("segments", static_cast<std::int64_t>(clocks.earlier_segments));
  w.attribute("format", std::string("jamflow-checkpoint-1"));
  w.close();
}

Checkpoint read_checkpoint(MPI_Comm comm, const std::string& path) {
  io::H5Reader r(comm, path);
  // Written by jamflow from its first version on; another HDF5 file is not a checkpoint.
  if (r.has_attribute("format") && r.attribute_string("format") != "jamflow-checkpoint-1")
    refuse(path, "attribute format = '" + r.attribute_string("format") + "', expected 'jamflow-checkpoint-1'");
  Checkpoint c;
  c.configuration.box = {r.attribute_double("lx"), r.attribute_double("ly"), r.attribute_double("lz")};
  c.configuration.strain = r.attribute_double("strain");
  c.strain_start = r.attribute_double("strain_start");
  const auto pos = r.read_double("/particles/position");
  c.configuration.radius = r.read_double("/particles/radius");
  const auto keys = r.read_int64("/contacts/gids");
  const auto xi = r.read_double("/contacts/xi_t");
  const auto state = r.read_int32("/contacts/state");
  check_lengths(path, c.configuration.radius.size(), pos.size(), keys.size(), xi.size(), state.size());
  for (std::size_t k = 0; k < c.configuration.radius.size(); ++k)
    c.configuration.position.push_back({pos[3 * k], pos[3 * k + 1], pos[3 * k + 2]});
  for (std::size_t k = 0; k < state.size(); ++k)
    c.contacts.push_back({keys[2 * k], keys[2 * k + 1], {xi[3 * k], xi[3 * k + 1], xi[3 * k + 2]}, state[k]});
  for (auto o : r.read_int64("/decomposition/owners")) c.owners.push_back(static_cast<int>(o));
  c.flow_state = r.read_double("/flow_state");
  c.ranks = static_cast<int>(r.attribute_int64("ranks"));
  c.time = r.attribute_double("time");
  c.step = r.attribute_int64("step");
  c.kn = r.attribute_double("kn");
  // Absent from checkpoints written before the error controller existed: no cap.
  c.dt_error_cap = r.has_attribute("dt_error_cap") ? r.attribute_double("dt_error_cap")
                                                   : std::numeric_limits<double>::infinity();
  c.clocks.next_output = r.attribute_double("next_output");
  c.clocks.next_snapshot = r.attribute_double("next_snapshot");
  c.clocks.next_checkpoint = r.attribute_double("next_checkpoint");
  c.clocks.snapshot_index = r.attribute_int64("snapshot_index");
  c.clocks.interval.max_overlap = r.attribute_double("interval_max_overlap");
  c.clocks.interval.dt_sum = r.attribute_double("interval_dt_sum");
  c.clocks.interval.steps = r.attribute_int64("interval_steps");
  c.clocks.interval.cg = r.attribute_int64("interval_cg");
  // Absent from checkpoints written before kn adapted between rows: the row interval's.
  c.clocks.since_adaptation = AdaptationWindow{c.clocks.interval.max_overlap, c.clocks.interval.steps};
  if (r.has_attribute("adaptation_steps")) {
    c.clocks.since_adaptation.max_overlap = r.attribute_double("adaptation_max_overlap");
    c.clocks.since_adaptation.steps = r.attribute_int64("adaptation_steps");
  }
  // Absent from checkpoints written before a run's cost was carried across restarts: unknown.
  c.clocks.earlier_wall_seconds = r.has_attribute("wall_seconds") ? r.attribute_double("wall_seconds") : -1.0;
  c.clocks.earlier_segments = r.has_attribute("segments") ? r.attribute_int64("segments") : -1;
  check_scalars(path, c);
  check_contacts(path, c);
  const std::string problem = implausibility(c.configuration, [](std::size_t k) {
    return "particle " + std::to_string(k) + " (/particles row " + std::to_string(k) + ")";
  });
  if (!problem.empty()) refuse(path, problem);
  return c;
}

Configuration gather_configuration(MPI_Comm comm, const ParticleStore& s, const LeesEdwards& le) {
  struct Rec {
    std::int64_t gid;
    double a, x, y, z;
  };
  std::vector<Rec> mine;
  for (std::size_t i = 0; i < s.n_owned; ++i)
    mine.push_back({s.gid[i], s.radius[i], s.position[i].x, s.position[i].y, s.position[i].z});
  int size = 0;
  MPI_Comm_size(comm, &size);
  int n = static_cast<int>(mine.size() * sizeof(Rec));
  std::vector<int> counts(size), displs(size, 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
  std::vector<Rec> all((displs.back() + counts.back()) / sizeof(Rec));
  MPI_Allgatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, comm);
  Configuration c;
  c.box = le.box();
  c.strain = le.strain();
  c.radius.resize(all.size());
  c.position.resize(all.size());
  for (const Rec& r : all) {
    c.radius[r.gid] = r.a;
    c.position[r.gid] = {r.x, r.y, r.z};
  }
  return c;
}

}  // namespace jamflow::simulation
