// Snapshot writer/reader and XDMF sidecar (layout: docs/output-formats.md).
#include "jamflow/io/snapshot.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <unordered_map>

#include "jamflow/io/atomic_file.hpp"
#include "jamflow/io/h5_file.hpp"

namespace jamflow::io {
namespace {

// Vec3 arrays are written as N x 3 doubles without copying.
static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>,
              "Vec3 must be three packed doubles");
const double* as_doubles(const Vec3* v) { return reinterpret_cast<const double*>(v); }

constexpr std::int64_t kFormatVersion = 1;

bool all_true(MPI_Comm comm, bool local) {
  int in = local ? 1 : 0, out = 0;
  MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LAND, comm);
  return out != 0;
}

/// Empty string if this rank's input is consistent, else the first problem found.
std::string check_input(const SnapshotData& data) {
  const ParticleView& p = data.particles;
  if (p.n > 0 &&
      (p.gid == nullptr || p.radius == nullptr || p.position == nullptr || p.velocity == nullptr || p.omega == nullptr))
    return "particles: a null array with n = " + std::to_string(p.n);
  if (data.pairs == nullptr) return "";
  const PairRecords& q = *data.pairs;
  const std::size_t m = q.size();
  if (q.kind.size() != m || q.force.size() != m || q.normal_force.size() != m || q.separation.size() != m)
    return "pairs: arrays gids/kind/force/normal_force/separation differ in length";
  for (std::size_t k = 0; k < m; ++k) {
    if (q.gids[k][0] >= q.gids[k][1]) return "pairs: gids[" + std::to_string(k) + "] must satisfy lower < upper";
    const bool named = q.kind_names.empty() || q.kind[k] < static_cast<std::int32_t>(q.kind_names.size());
    if (q.kind[k] < 0 || !named)
      return "pairs: kind[" + std::to_string(k) + "] must be in [0, " + std::to_string(q.kind_names.size()) +
             ") (an index into kind_names)";
  }
  return "";
}

/// Positions of all particles indexed by gid (every rank); only needed for pair endpoints.
std::vector<Vec3> gather_positions_by_gid(MPI_Comm comm, const ParticleView& p) {
  int size = 1;
  MPI_Comm_size(comm, &size);
  std::vector<double> local(4 * p.n);  // gid, x, y, z (gids < 2^53 are exact as doubles)
  for (std::size_t i = 0; i < p.n; ++i) {
    local[4 * i] = static_cast<double>(p.gid[i]);
    local[4 * i + 1] = p.position[i].x;
    local[4 * i + 2] = p.position[i].y;
    local[4 * i + 3] = p.position[i].z;
  }
  int n_local = static_cast<int>(local.size());
  std::vector<int> counts(size), displs(size, 0);
  MPI_Allgather(&n_local, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
  std::vector<double> all(displs[size - 1] + counts[size - 1]);
  MPI_Allgatherv(local.data(), n_local, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, comm);
  std::vector<Vec3> by_gid(all.size() / 4);
  for (std::size_t i = 0; i < by_gid.size(); ++i)
    by_gid[static_cast<std::size_t>(all[4 * i])] = {all[4 * i + 1], all[4 * i + 2], all[4 * i + 3]};
  return by_gid;
}

/// The ranks' kind names as one comma-separated string: those of the rank with the longest
/// list (a rank without pairs passes none); ranks that pass names must all pass these.
std::string agreed_kind_names(MPI_Comm comm, const std::vector<std::string>& names) {
  std::string mine;
  for (const auto& n : names) mine += (mine.empty() ? "" : ",") + n;
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  struct {
    int length, rank;
  } in{static_cast<int>(mine.size()), rank}, out{0, 0};
  MPI_Allreduce(&in, &out, 1, MPI_2INT, MPI_MAXLOC, comm);
  std::string agreed = mine;
  agreed.resize(static_cast<std::size_t>(out.length));
  MPI_Bcast(agreed.data(), out.length, MPI_CHAR, out.rank, comm);
  if (!all_true(comm, mine.empty() || mine == agreed))
    throw std::invalid_argument("write_snapshot: ranks passed different pair kind names");
  return agreed;
}

void write_pairs(H5Writer& w, MPI_Comm comm, const SnapshotData& data) {
  static const PairRecords no_pairs;
  const PairRecords& q = data.pairs != nullptr ? *data.pairs : no_pairs;
  const std::size_t m = q.size();
  std::vector<std::int64_t> gids(2 * m);
  for (std::size_t k = 0; k < m; ++k) {
    gids[2 * k] = q.gids[k][0];
    gids[2 * k + 1] = q.gids[k][1];
  }
  w.write_concat("pairs/gids", gids.data(), m, 2);
  w.write_concat("pairs/kind", q.kind.data(), m, 1);
  w.write_concat("pairs/force", as_doubles(q.force.data()), m, 3);
  w.write_concat("pairs/normal_force", q.normal_force.data(), m, 1);
  w.write_concat("pairs/separation", as_doubles(q.separation.data()), m, 3);
  w.attribute("kind_names", agreed_kind_names(comm, q.kind_names), "/pairs");

  // Drawing aids for ParaView: line k runs from x_lower to x_lower + separation, so a pair
  // across the (Lees-Edwards) periodic boundary is drawn as a short line, not across the box.
  const std::vector<Vec3> x = gather_positions_by_gid(comm, data.particles);
  std::vector<Vec3> endpoints(2 * m);
  for (std::size_t k = 0; k < m; ++k) {
    const auto lower = static_cast<std::size_t>(q.gids[k][0]);
    if (lower >= x.size() || static_cast<std::size_t>(q.gids[k][1]) >= x.size())
      throw std::invalid_argument("write_snapshot: pair gid beyond the particle count");
    endpoints[2 * k] = x[lower];
    endpoints[2 * k + 1] = x[lower] + q.separation[k];
  }
  std::int64_t n_local = static_cast<std::int64_t>(m), offset = 0;
  MPI_Exscan(&n_local, &offset, 1, MPI_INT64_T, MPI_SUM, comm);
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  if (rank == 0) offset = 0;
  std::vector<std::int64_t> connectivity(2 * m);
  for (std::size_t k = 0; k < m; ++k) {
    connectivity[2 * k] = 2 * (offset + static_cast<std::int64_t>(k));
    connectivity[2 * k + 1] = connectivity[2 * k] + 1;
  }
  w.write_concat("pairs/endpoints", as_doubles(endpoints.data()), 2 * m, 3);
  w.write_concat("pairs/connectivity", connectivity.data(), m, 2);
}

std::string data_item(const std::string& dims, const char* type, int precision, const std::string& h5_name,
                      const std::string& dataset) {
  return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + type + "\" Precision=\"" + std::to_string(precision) +
         "\" Format=\"HDF\">" + h5_name + ":" + dataset + "</DataItem>";
}

std::string attribute_item(const std::string& name, const char* kind, const char* center, const std::string& item) {
  return "      <Attribute Name=\"" + name + "\" AttributeType=\"" + kind + "\" Center=\"" + center + "\">\n        " +
         item + "\n      </Attribute>\n";
}

std::string xdmf_text(const std::string& h5_name, const SnapshotFrame& frame, std::int64_t n, std::int64_t m) {
  const std::string N = std::to_string(n), M = std::to_string(m);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<Xdmf Version=\"3.0\">\n  <Domain>\n"
    << "    <Grid Name=\"particles\" GridType=\"Uniform\">\n"
    << "      <Time Value=\"" << format_double_exact(frame.strain) << "\"/>\n"
    << "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << N << "\" NodesPerElement=\"1\"/>\n"
    << "      <Geometry GeometryType=\"XYZ\">\n        "
    << data_item(N + " 3", "Float", 8, h5_name, "/particles/position") << "\n      </Geometry>\n"
    << attribute_item("radius", "Scalar", "Node", data_item(N, "Float", 8, h5_name, "/particles/radius"))
    << attribute_item("gid", "Scalar", "Node", data_item(N, "Int", 8, h5_name, "/particles/gid"))
    << attribute_item("velocity", "Vector", "Node", data_item(N + " 3", "Float", 8, h5_name, "/particles/velocity"))
    << attribute_item("omega", "Vector", "Node", data_item(N + " 3", "Float", 8, h5_name, "/particles/omega"))
    << "    </Grid>\n";
  if (m > 0) {
    x << "    <Grid Name=\"pairs\" GridType=\"Uniform\">\n"
      << "      <Time Value=\"" << format_double_exact(frame.strain) << "\"/>\n"
      << "      <Topology TopologyType=\"Polyline\" NumberOfElements=\"" << M << "\" NodesPerElement=\"2\">\n        "
      << data_item(M + " 2", "Int", 8, h5_name, "/pairs/connectivity") << "\n      </Topology>\n"
      << "      <Geometry GeometryType=\"XYZ\">\n        "
      << data_item(std::to_string(2 * m) + " 3", "Float", 8, h5_name, "/pairs/endpoints") << "\n      </Geometry>\n"
      << attribute_item("kind", "Scalar", "Cell", data_item(M, "Int", 4, h5_name, "/pairs/kind"))
      << attribute_item("force", "Vector", "Cell", data_item(M + " 3", "Float", 8, h5_name, "/pairs/force"))
      << attribute_item("normal_force", "Scalar", "Cell", data_item(M, "Float", 8, h5_name, "/pairs/normal_force"))
      << "    </Grid>\n";
  }
  x << "  </Domain>\n</Xdmf>\n";
  return x.str();
}

/// "a,b,c" -> {"a", "b", "c"}; "" -> {}.
std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string name;
  while (std::getline(in, name, ',')) out.push_back(name);
  return out;
}

std::vector<Vec3> to_vec3(const std::vector<double>& flat) {
  std::vector<Vec3> out(flat.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
  return out;
}

}  // namespace

ParticleView ParticleView::owned(const ParticleStore& s) {
  return {s.gid.data(), s.radius.data(), s.position.data(), s.velocity.data(), s.omega.data(), s.n_owned};
}

std::string xdmf_path(const std::string& path) {
  const std::string ext = ".h5";
  if (path.size() > ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0)
    return path.substr(0, path.size() - ext.size()) + ".xmf";
  return path + ".xmf";
}

void write_snapshot(MPI_Comm comm, const std::string& path, const SnapshotData& data,
                    std::function<void()> before_write) {
  const std::string problem = check_input(data);
  if (!all_true(comm, problem.empty()))
    throw std::invalid_argument("write_snapshot('" + path +
                                "'): " + (problem.empty() ? "invalid input on another rank" : problem));
  const bool any_pairs = !all_true(comm, data.pairs == nullptr);

  const ParticleView& p = data.particles;
  const std::vector<std::int64_t> gids(p.gid, p.gid + p.n);
  std::int64_t n_total = 0, m_total = 0;
  {
    H5Writer w(comm, path, std::move(before_write));
    // Room for the data twice over (88 bytes a particle, at most 128 a pair) and the metadata.
    std::uint64_t counts[2] = {p.n, data.pairs != nullptr ? data.pairs->size() : 0}, all[2] = {0, 0};
    MPI_Allreduce(counts, all, 2, MPI_UINT64_T, MPI_SUM, comm);
    w.check_room(2 * (88 * all[0] + 128 * all[1]) + 16384);
    w.write_rows_by_gid("particles/gid", gids, gids.data(), 1);
    w.write_rows_by_gid("particles/radius", gids, p.radius, 1);
    w.write_rows_by_gid("particles/position", gids, as_doubles(p.position), 3);
    w.write_rows_by_gid("particles/velocity", gids, as_doubles(p.velocity), 3);
    w.write_rows_by_gid("particles/omega", gids, as_doubles(p.omega), 3);
    const SnapshotFrame& f = data.frame;
    w.attribute("format", std::string("jamflow-snapshot"));
    w.attribute("format_version", kFormatVersion);
    w.attribute("strain", f.strain);
    w.attribute("shift", f.shift);
    w.attribute("time", f.time);
    w.attribute("shear_rate", f.shear_rate);
    w.attribute("lx", f.box.lx);
    w.attribute("ly", f.box.ly);
    w.attribute("lz", f.box.lz);
    w.attribute("step", f.step);
    std::int64_t n_local = static_cast<std::int64_t>(p.n);
    MPI_Allreduce(&n_local, &n_total, 1, MPI_INT64_T, MPI_SUM, comm);
    w.attribute("n_particles", n_total);
    if (any_pairs) {
      std::int64_t m_local = data.pairs != nullptr ? static_cast<std::int64_t>(data.pairs->size()) : 0;
      MPI_Allreduce(&m_local, &m_total, 1, MPI_INT64_T, MPI_SUM, comm);
      write_pairs(w, comm, data);
      w.attribute("n_pairs", m_total);
    }
    w.close();
  }
  // The sidecar appears after the data it points to.
  int rank = 0, ok = 1;
  MPI_Comm_rank(comm, &rank);
  std::string error;
  if (rank == 0) {
    try {
      const std::string h5_name = std::filesystem::path(path).filename().string();
      write_file_atomically(xdmf_path(path), xdmf_text(h5_name, data.frame, n_total, m_total));
    } catch (const std::exception& e) {
      ok = 0;
      error = e.what();
    }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, comm);
  if (!ok) throw std::runtime_error("write_snapshot: XDMF sidecar of '" + path + "': " + error);
}

SnapshotFile read_snapshot(MPI_Comm comm, const std::string& path) {
  H5Reader r(comm, path);
  SnapshotFile s;
  s.frame.strain = r.attribute_double("strain");
  s.frame.shift = r.attribute_double("shift");
  s.frame.time = r.attribute_double("time");
  s.frame.shear_rate = r.attribute_double("shear_rate");
  s.frame.box.lx = r.attribute_double("lx");
  s.frame.box.ly = r.attribute_double("ly");
  s.frame.box.lz = r.attribute_double("lz");
  s.frame.step = r.attribute_int64("step");
  s.gid = r.read_int64("particles/gid");
  s.radius = r.read_double("particles/radius");
  s.position = to_vec3(r.read_double("particles/position"));
  s.velocity = to_vec3(r.read_double("particles/velocity"));
  s.omega = to_vec3(r.read_double("particles/omega"));
  const std::size_t n = s.gid.size();
  if (s.radius.size() != n || s.position.size() != n || s.velocity.size() != n || s.omega.size() != n)
    throw std::runtime_error("snapshot '" + path + "': /particles datasets differ in length");
  s.has_pairs = r.has_dataset("pairs/gids");
  if (s.has_pairs) {
    const auto g = r.read_int64("pairs/gids");
    s.pairs.gids.resize(g.size() / 2);
    for (std::size_t k = 0; k < s.pairs.gids.size(); ++k) s.pairs.gids[k] = {g[2 * k], g[2 * k + 1]};
    s.pairs.kind = r.read_int32("pairs/kind");
    s.pairs.kind_names = r.has_attribute("kind_names", "/pairs")
                             ? split_names(r.attribute_string("kind_names", "/pairs"))
                             : std::vector<std::string>{"contact", "repulsion", "attraction"};
    s.pairs.force = to_vec3(r.read_double("pairs/force"));
    s.pairs.normal_force = r.read_double("pairs/normal_force");
    s.pairs.separation = to_vec3(r.read_double("pairs/separation"));
    const std::size_t m = s.pairs.size();
    if (s.pairs.kind.size() != m || s.pairs.force.size() != m || s.pairs.normal_force.size() != m ||
        s.pairs.separation.size() != m)
      throw std::runtime_error("snapshot '" + path + "': /pairs datasets differ in length");
  }
  return s;
}

namespace {

/// Copies the rows `rows` of the particle arrays and the pairs among them.
SnapshotFile take_rows(const SnapshotFile& in, const std::vector<std::size_t>& rows) {
  SnapshotFile out;
  out.frame = in.frame;
  out.has_pairs = in.has_pairs;
  out.pairs.kind_names = in.pairs.kind_names;
  std::unordered_map<GlobalId, bool> kept;
  for (std::size_t row : rows) {
    out.gid.push_back(in.gid[row]);
    out.radius.push_back(in.radius[row]);
    out.position.push_back(in.position[row]);
    out.velocity.push_back(in.velocity[row]);
    out.omega.push_back(in.omega[row]);
    kept[in.gid[row]] = true;
  }
  for (std::size_t k = 0; k < in.pairs.size(); ++k) {
    if (kept.count(in.pairs.gids[k][0]) == 0 || kept.count(in.pairs.gids[k][1]) == 0) continue;
    out.pairs.gids.push_back(in.pairs.gids[k]);
    out.pairs.kind.push_back(in.pairs.kind[k]);
    out.pairs.force.push_back(in.pairs.force[k]);
    out.pairs.normal_force.push_back(in.pairs.normal_force[k]);
    out.pairs.separation.push_back(in.pairs.separation[k]);
  }
  return out;
}

}  // namespace

SnapshotFile read_snapshot(MPI_Comm comm, const std::string& path, const std::vector<GlobalId>& gids) {
  SnapshotFile all = read_snapshot(comm, path);
  std::vector<std::size_t> rows;
  rows.reserve(gids.size());
  for (GlobalId g : gids) {
    // Rows are in global-id order (row == gid) by construction of the writer.
    if (g < 0 || static_cast<std::size_t>(g) >= all.size() || all.gid[g] != g)
      throw std::runtime_error("snapshot '" + path + "': no particle with gid " + std::to_string(g));
    rows.push_back(static_cast<std::size_t>(g));
  }
  return take_rows(all, rows);
}

SnapshotFile select_particles(const SnapshotFile& file,
                              const std::function<bool(const SnapshotFile&, std::size_t)>& keep) {
  std::vector<std::size_t> rows;
  for (std::size_t row = 0; row < file.size(); ++row)
    if (keep(file, row)) rows.push_back(row);
  return take_rows(file, rows);
}

}  // namespace jamflow::io
