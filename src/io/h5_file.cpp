// Parallel HDF5 writer/reader (C API, MPI-IO driver with collective transfers, as probed in
// docs/output-formats.md). RAII handles below keep no global state.
#include "jamflow/io/h5_file.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "jamflow/input_error.hpp"

namespace jamflow::io {
namespace {

/// Owns one HDF5 identifier and closes it with the matching H5?close function.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), closer_(o.closer_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      closer_ = o.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && closer_ != nullptr) closer_(id_);
    id_ = H5I_INVALID_HID;
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  /// Gives up ownership without closing (the caller closes it, once).
  hid_t release() { return std::exchange(id_, H5I_INVALID_HID); }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

/// The innermost entry of HDF5's error stack (where the error was detected, e.g. "file
/// signature not found", "truncated file: eof = ..."), or "" when the stack is empty.
std::string innermost_hdf5_message() {
  std::string message;
  auto first = [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
    if (n == 0 && e->desc != nullptr) *static_cast<std::string*>(out) = e->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, first, &message);
  return message;
}

/// What a failed HDF5 call means: while writing, a failure of the run (std::runtime_error);
/// while reading, a damaged or foreign file, which is bad input (InputError).
enum class Side { write, read };

/// "; N bytes free on its filesystem" for a failed write: HDF5 and Open MPI's MPI-IO report a
/// full disk only as "file write failed" (the errno stays inside Open MPI), so the line says
/// what the filesystem holds at the failure.
std::string free_space_note(const std::string& file) {
  std::string dir = std::filesystem::path(file).parent_path().string();
  if (dir.empty()) dir = ".";
  struct statvfs fs {};
  if (::statvfs(dir.c_str(), &fs) != 0) return {};
  const unsigned long long bytes = static_cast<unsigned long long>(fs.f_bavail) * fs.f_frsize;
  return "; " + std::to_string(bytes) + " bytes free on its filesystem";
}

[[noreturn]] void hdf5_failure(Side side, const std::string& file, const std::string& what) {
  const std::string inner = innermost_hdf5_message();
  const std::string note = side == Side::write ? free_space_note(file) : std::string();
  const std::string message = "HDF5 file '" + file + "': " + what +
                              (inner.empty() && note.empty() ? "" : " (HDF5: " + inner + note + ")");
  if (side == Side::read) throw InputError(message);
  throw std::runtime_error(message);
}

/// Wraps an id returned by an HDF5 call, throwing (naming file and object) when it failed.
Handle checked(hid_t id, Handle::Closer closer, const std::string& file, const std::string& what,
               Side side = Side::write) {
  if (id < 0) hdf5_failure(side, file, what + " failed");
  return Handle(id, closer);
}

void check_status(herr_t status, const std::string& file, const std::string& what, Side side = Side::write) {
  if (status < 0) hdf5_failure(side, file, what + " failed");
}

template <class T>
hid_t native_type();
template <>
hid_t native_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t native_type<std::int64_t>() {
  return H5T_NATIVE_INT64;
}
template <>
hid_t native_type<std::int32_t>() {
  return H5T_NATIVE_INT32;
}

// Not one helper with native_type: HDF5 and MPI type handles differ (hid_t, MPI_Datatype).
template <class T>
MPI_Datatype mpi_type();
template <>
MPI_Datatype mpi_type<double>() {
  return MPI_DOUBLE;
}
template <>
MPI_Datatype mpi_type<std::int64_t>() {
  return MPI_INT64_T;
}

// parallel::rank_of/size_of again: io may not use parallel (docs/architecture.md, "Modules (bottom to top)").
int comm_rank(MPI_Comm comm) {
  int r = 0;
  MPI_Comm_rank(comm, &r);
  return r;
}
int comm_size(MPI_Comm comm) {
  int s = 1;
  MPI_Comm_size(comm, &s);
  return s;
}

bool all_true(MPI_Comm comm, bool local) {
  int in = local ? 1 : 0, out = 0;
  MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LAND, comm);
  return out != 0;
}

/// True if every component of the absolute or relative path `path` exists as a link.
bool link_exists(hid_t file, const std::string& path) {
  std::string partial;
  std::size_t pos = 0;
  while (pos <= path.size()) {
    std::size_t next = path.find('/', pos);
    if (next == std::string::npos) next = path.size();
    if (next > pos) {
      partial += "/" + path.substr(pos, next - pos);
      if (H5Lexists(file, partial.c_str(), H5P_DEFAULT) <= 0) return false;
    }
    pos = next + 1;
  }
  return true;
}

/// Opens group `path`, creating it (and its parents) if missing.
Handle open_or_create_group(hid_t file, const std::string& path, const std::string& fname) {
  if (path.empty() || path == "/") return checked(H5Gopen2(file, "/", H5P_DEFAULT), H5Gclose, fname, "open /");
  if (link_exists(file, path))
    return checked(H5Oopen(file, path.c_str(), H5P_DEFAULT), H5Oclose, fname, "open " + path);
  Handle lcpl = checked(H5Pcreate(H5P_LINK_CREATE), H5Pclose, fname, "H5Pcreate");
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  return checked(H5Gcreate2(file, path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose, fname,
                 "create group " + path);
}

/// File dataspace (rows) or (rows x ncols); ncols == 1 gives a 1-D dataset.
Handle make_space(std::uint64_t rows, int ncols, const std::string& fname) {
  hsize_t dims[2] = {rows, static_cast<hsize_t>(ncols)};
  return checked(H5Screate_simple(ncols == 1 ? 1 : 2, dims, nullptr), H5Sclose, fname, "H5Screate");
}

/// Selects rows [row0, row0 + nrows) of `space` (all columns), or nothing.
void select_rows(hid_t space, std::uint64_t row0, std::uint64_t nrows, int ncols) {
  if (nrows == 0) {
    H5Sselect_none(space);
    return;
  }
  hsize_t start[2] = {row0, 0};
  hsize_t count[2] = {nrows, static_cast<hsize_t>(ncols)};
  H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
}

/// Memory dataspace for nrows x ncols contiguous values (a 1-element, empty selection if 0).
Handle memory_space(std::uint64_t nrows, int ncols, const std::string& fname) {
  hsize_t n = std::max<hsize_t>(1, nrows * static_cast<hsize_t>(ncols));
  Handle space = checked(H5Screate_simple(1, &n, nullptr), H5Sclose, fname, "H5Screate");
  if (nrows == 0) H5Sselect_none(space.get());
  return space;
}

/// Writes a scalar or 1-D array attribute (replacing an existing one) on `object`.
template <class T>
void write_attribute_array(hid_t file, const std::string& object, const std::string& name, const T* values, hsize_t n,
                           bool scalar, const std::string& fname) {
  Handle obj = open_or_create_group(file, object, fname);
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  Handle space = scalar ? checked(H5Screate(H5S_SCALAR), H5Sclose, fname, "H5Screate")
                        : checked(H5Screate_simple(1, &n, nullptr), H5Sclose, fname, "H5Screate");
  Handle attr = checked(H5Acreate2(obj.get(), name.c_str(), native_type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                        H5Aclose, fname, "create attribute " + object + ":" + name);
  check_status(H5Awrite(attr.get(), native_type<T>(), values), fname, "write attribute " + name);
}

/// Creates dataset `name` of n_total rows x ncols and writes this rank's rows
/// [first, first + n_rows) from `data` collectively (every rank calls it; n_rows may be 0).
template <class T>
void create_and_write_rows(MPI_Comm comm, hid_t file, hid_t dxpl, const std::string& fname, const std::string& name,
                           std::int64_t n_total, std::int64_t first, std::int64_t n_rows, int ncols, const T* data) {
  if (link_exists(file, name))
    throw std::invalid_argument("H5Writer '" + fname + "': dataset " + name + " written twice");
  Handle lcpl = checked(H5Pcreate(H5P_LINK_CREATE), H5Pclose, fname, "H5Pcreate");
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  Handle fspace = make_space(n_total, ncols, fname);
  const hid_t created = H5Dcreate2(file, name.c_str(), native_type<T>(), fspace.get(), lcpl.get(), H5P_DEFAULT,
                                   H5P_DEFAULT);
  if (!all_true(comm, created >= 0)) {
    if (created >= 0) H5Dclose(created);
    hdf5_failure(Side::write, fname, "create dataset " + name + " failed");
  }
  Handle ds(created, H5Dclose);
  if (n_total == 0) return;
  select_rows(fspace.get(), first, n_rows, ncols);
  Handle mspace = memory_space(n_rows, ncols, fname);
  const T dummy{};  // HDF5 wants a non-null buffer even for an empty selection
  const herr_t status = H5Dwrite(ds.get(), native_type<T>(), mspace.get(), fspace.get(), dxpl,
                                 n_rows == 0 || data == nullptr ? &dummy : data);
  // A collective write may fail on some ranks only (the ranks that did the I/O): agree, so
  // that every rank throws here and none goes on alone to the next collective call.
  if (!all_true(comm, status >= 0)) hdf5_failure(Side::write, fname, "write dataset " + name + " failed");
}

/// True on every rank if all ranks hold the same bytes (bitwise AND == bitwise OR).
bool same_on_all_ranks(MPI_Comm comm, std::uint64_t bits) {
  std::uint64_t band = 0, bor = 0;
  MPI_Allreduce(&bits, &band, 1, MPI_UINT64_T, MPI_BAND, comm);
  MPI_Allreduce(&bits, &bor, 1, MPI_UINT64_T, MPI_BOR, comm);
  return band == bor;
}

/// fsync; false (with the reason) if the data could not be made durable.
bool fsync_file(const std::string& path, std::string& why) {
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) {
    why = std::string("open for fsync: ") + std::strerror(errno);
    return false;
  }
  const bool ok = ::fsync(fd) == 0;
  if (!ok) why = std::string("fsync: ") + std::strerror(errno);
  ::close(fd);
  return ok;
}

/// Runs one rank's part of a collective write step and agrees on its outcome: if it failed
/// on any rank, every rank throws (this rank's message, or one naming the step).
template <class F>
void agreed(MPI_Comm comm, const std::string& fname, const std::string& what, F&& f) {
  std::string error;
  try {
    f();
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (all_true(comm, error.empty())) return;
  if (error.empty()) error = "HDF5 file '" + fname + "': " + what + " failed on another rank";
  throw std::runtime_error(error);
}

}  // namespace

struct H5State {
  Handle file;
  Handle dxpl;                    ///< collective transfer property list
  std::uintmax_t file_bytes = 0;  ///< size of a file opened for reading
};

namespace {

std::unique_ptr<H5State> open_state(MPI_Comm comm, const std::string& file_path, bool create) {
  auto state = std::make_unique<H5State>();
  Handle fapl = checked(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, file_path, "H5Pcreate");
  check_status(H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL), file_path, "H5Pset_fapl_mpio");
  hid_t file = create ? H5Fcreate(file_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get())
                      : H5Fopen(file_path.c_str(), H5F_ACC_RDONLY, fapl.get());
  // Collective outcome so that no rank continues alone.
  if (!all_true(comm, file >= 0)) {
    if (file >= 0) H5Fclose(file);
    hdf5_failure(create ? Side::write : Side::read, file_path,
                 create ? "cannot create it" : "cannot open it: not a readable HDF5 file");
  }
  state->file = Handle(file, H5Fclose);
  state->dxpl = checked(H5Pcreate(H5P_DATASET_XFER), H5Pclose, file_path, "H5Pcreate");
  check_status(H5Pset_dxpl_mpio(state->dxpl.get(), H5FD_MPIO_COLLECTIVE), file_path, "H5Pset_dxpl_mpio");
  return state;
}

}  // namespace

void set_hdf5_error_printing(bool on) {
  if (on)
    H5Eset_auto2(H5E_DEFAULT, reinterpret_cast<H5E_auto2_t>(H5Eprint2), stderr);
  else
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

// ------------------------------------------------------------------------------- H5Writer

namespace {

/// Room kept free for the close (docs/output-formats.md, "Full disk"): HDF5 writes its
/// metadata (and small raw data it gathered) at H5Fclose; if that fails, HDF5 1.10 keeps a
/// half-closed file that crashes MPI_Finalize (SIGSEGV in H5F__close_cb). So rank 0 holds this
/// many allocated bytes in `<name>.tmp.room` from before the file is created until just before
/// it is closed, when it gives them back: the close then has room even if the disk filled up
/// in the meantime. (The file's metadata is a few kB, whatever the particle count.)
constexpr off_t kCloseReserve = 64 * 1024;

/// Rank 0: extends `scratch` to `bytes` allocated bytes (posix_fallocate), then truncates it
/// to `keep` (the rest is freed again). "" or why not.
std::string allocate_then_keep(const std::string& scratch, std::uint64_t bytes, off_t keep) {
  const int fd = ::open(scratch.c_str(), O_WRONLY | O_CREAT, 0600);
  if (fd < 0) return std::strerror(errno);
  const int e = ::posix_fallocate(fd, 0, static_cast<off_t>(std::max<std::uint64_t>(bytes, 1)));
  const int t = ::ftruncate(fd, keep) == 0 ? 0 : errno;
  ::close(fd);
  if (e != 0) return std::strerror(e);
  if (t != 0) return std::strerror(t);
  return {};
}

}  // namespace

H5Writer::H5Writer(MPI_Comm comm, std::string path, std::function<void()> before_write)
    : path_(std::move(path)), before_write_(std::move(before_write)) {
  MPI_Comm_dup(comm, &comm_);
  try {
    this->before_write();
    reserve(static_cast<std::uint64_t>(kCloseReserve));  // before any HDF5 file exists
    state_ = open_state(comm_, path_ + ".tmp", /*create=*/true);
  } catch (...) {
    release_reserve();
    MPI_Comm_free(&comm_);
    throw;
  }
}

H5Writer::~H5Writer() {
  if (!committed_) {
    // Interrupted write: drop the temporary, keep whatever sits under the final name. The
    // reserve goes first, so that HDF5's flush at the close has room.
    release_reserve();
    close_file();
    if (comm_rank(comm_) == 0) std::remove((path_ + ".tmp").c_str());
  }
  release_reserve();
  MPI_Comm_free(&comm_);
}

void H5Writer::close_file() { state_.reset(); }

bool H5Writer::close_file_checked() {
  // H5Fclose flushes the metadata cache: on a full disk this is where a write fails.
  if (!state_) return true;
  state_->dxpl.reset();
  // Closed once, whatever the outcome: a second H5Fclose after a failed one crashes HDF5.
  const hid_t file = state_->file.release();
  const bool ok = file < 0 || H5Fclose(file) >= 0;
  state_.reset();
  return ok;
}

void H5Writer::reserve(std::uint64_t bytes) {
  int ok = 1;
  std::string why;
  if (comm_rank(comm_) == 0) {
    // On top of the reserve already held (none before the file's creation).
    const std::uint64_t held = reserve_path_.empty() ? 0 : static_cast<std::uint64_t>(kCloseReserve);
    reserve_path_ = path_ + ".tmp.room";
    why = allocate_then_keep(reserve_path_, held + bytes, kCloseReserve);
    ok = why.empty() ? 1 : 0;
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, comm_);
  if (!ok)
    throw std::runtime_error("HDF5 file '" + path_ + "': no room for " + std::to_string(bytes) +
                             " bytes: " + (why.empty() ? "(on rank 0)" : why));
}

void H5Writer::release_reserve() {
  if (reserve_path_.empty()) return;
  std::remove(reserve_path_.c_str());
  reserve_path_.clear();
}

void H5Writer::check_room(std::uint64_t bytes) {
  if (!state_) throw std::logic_error("H5Writer: '" + path_ + "' is closed");
  before_write();
  reserve(bytes);
}

void H5Writer::close() {
  if (committed_) throw std::logic_error("H5Writer::close: '" + path_ + "' already closed");
  before_write();
  release_reserve();
  const bool closed = close_file_checked();
  // Every rank has closed the file before it appears under its name, and only if all did.
  if (!all_true(comm_, closed)) {
    committed_ = true;
    if (comm_rank(comm_) == 0) std::remove((path_ + ".tmp").c_str());
    hdf5_failure(Side::write, path_ + ".tmp", "closing (flushing) it failed");
  }
  before_write();
  int ok = 1;
  std::string why;
  if (comm_rank(comm_) == 0) {
    const std::string tmp = path_ + ".tmp";
    ok = fsync_file(tmp, why) && std::rename(tmp.c_str(), path_.c_str()) == 0 ? 1 : 0;
    if (!ok && why.empty()) why = std::strerror(errno);
    if (!ok) std::remove(tmp.c_str());
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, comm_);
  committed_ = true;
  if (!ok) throw std::runtime_error("H5Writer: cannot commit '" + path_ + ".tmp' as '" + path_ + "': " + why);
  before_write();
}

void H5Writer::close_without_commit_for_testing() {
  release_reserve();
  close_file();
  MPI_Barrier(comm_);
  committed_ = true;
}

template <class T>
void H5Writer::rows_by_gid_impl(const std::string& name, const std::vector<std::int64_t>& gids, const T* values,
                                int ncols) {
  if (!state_) throw std::logic_error("H5Writer: '" + path_ + "' is closed");
  if (ncols < 1) throw std::invalid_argument("write_rows_by_gid(" + name + "): ncols must be >= 1");
  const int size = comm_size(comm_), rank = comm_rank(comm_);
  std::int64_t n_local = static_cast<std::int64_t>(gids.size()), n_total = 0;
  MPI_Allreduce(&n_local, &n_total, 1, MPI_INT64_T, MPI_SUM, comm_);
  bool in_range = std::all_of(gids.begin(), gids.end(), [&](std::int64_t g) { return g >= 0 && g < n_total; });
  if (!all_true(comm_, in_range))
    throw std::invalid_argument("write_rows_by_gid(" + name + "): gids must lie in [0, " + std::to_string(n_total) +
                                ")");

  // Two-phase write: ship every row to the rank owning the contiguous gid block
  // [start[r], start[r+1]) (MPI_Alltoallv), then one collective hyperslab per rank.
  std::vector<std::int64_t> start(size + 1);
  for (int r = 0; r <= size; ++r) start[r] = n_total * r / size;
  auto owner = [&](std::int64_t g) {
    return static_cast<int>(std::upper_bound(start.begin(), start.end(), g) - start.begin()) - 1;
  };
  std::vector<int> send_rows(size, 0), recv_rows(size, 0);
  for (std::int64_t g : gids) ++send_rows[owner(g)];
  MPI_Alltoall(send_rows.data(), 1, MPI_INT, recv_rows.data(), 1, MPI_INT, comm_);
  std::vector<int> sdispl(size, 0), rdispl(size, 0);
  for (int r = 1; r < size; ++r) {
    sdispl[r] = sdispl[r - 1] + send_rows[r - 1];
    rdispl[r] = rdispl[r - 1] + recv_rows[r - 1];
  }
  const int n_recv = rdispl[size - 1] + recv_rows[size - 1];
  std::vector<std::int64_t> send_gid(gids.size());
  std::vector<T> send_val(gids.size() * ncols);
  std::vector<int> fill(sdispl);
  for (std::size_t i = 0; i < gids.size(); ++i) {
    const int slot = fill[owner(gids[i])]++;
    send_gid[slot] = gids[i];
    std::copy(values + i * ncols, values + (i + 1) * ncols, send_val.begin() + slot * ncols);
  }
  std::vector<std::int64_t> recv_gid(n_recv);
  MPI_Alltoallv(send_gid.data(), send_rows.data(), sdispl.data(), MPI_INT64_T, recv_gid.data(), recv_rows.data(),
                rdispl.data(), MPI_INT64_T, comm_);
  auto scale = [ncols](std::vector<int> v) {
    for (int& x : v) x *= ncols;
    return v;
  };
  std::vector<T> recv_val(static_cast<std::size_t>(n_recv) * ncols);
  MPI_Alltoallv(send_val.data(), scale(send_rows).data(), scale(sdispl).data(), mpi_type<T>(), recv_val.data(),
                scale(recv_rows).data(), scale(rdispl).data(), mpi_type<T>(), comm_);

  const std::int64_t block0 = start[rank], block_rows = start[rank + 1] - start[rank];
  std::vector<T> block(static_cast<std::size_t>(block_rows) * ncols);
  std::vector<char> seen(block_rows, 0);
  bool permutation = n_recv == block_rows;
  for (int i = 0; i < n_recv && permutation; ++i) {
    const std::int64_t row = recv_gid[i] - block0;
    if (seen[row]) {
      permutation = false;
      break;
    }
    seen[row] = 1;
    std::copy(recv_val.begin() + i * ncols, recv_val.begin() + (i + 1) * ncols, block.begin() + row * ncols);
  }
  if (!all_true(comm_, permutation))
    throw std::invalid_argument("write_rows_by_gid(" + name +
                                "): the gids of all ranks must be "
                                "a permutation of 0.." +
                                std::to_string(n_total - 1));

  before_write();
  create_and_write_rows(comm_, state_->file.get(), state_->dxpl.get(), path_, name, n_total, block0, block_rows, ncols,
                        block.empty() ? nullptr : block.data());
}

template <class T>
void H5Writer::concat_impl(const std::string& name, const T* values, std::size_t n_local_rows, int ncols) {
  if (!state_) throw std::logic_error("H5Writer: '" + path_ + "' is closed");
  if (ncols < 1) throw std::invalid_argument("write_concat(" + name + "): ncols must be >= 1");
  const int size = comm_size(comm_);
  std::int64_t n_local = static_cast<std::int64_t>(n_local_rows), offset = 0, n_total = 0;
  // Rank r's rows start after those of ranks 0..r-1.
  MPI_Exscan(&n_local, &offset, 1, MPI_INT64_T, MPI_SUM, comm_);
  if (comm_rank(comm_) == 0) offset = 0;  // MPI_Exscan leaves rank 0's result undefined
  MPI_Allreduce(&n_local, &n_total, 1, MPI_INT64_T, MPI_SUM, comm_);
  std::vector<std::int64_t> per_rank(size);
  MPI_Allgather(&n_local, 1, MPI_INT64_T, per_rank.data(), 1, MPI_INT64_T, comm_);

  hid_t file = state_->file.get();
  before_write();
  create_and_write_rows(comm_, file, state_->dxpl.get(), path_, name, n_total, offset, n_local, ncols, values);
  before_write();
  agreed(comm_, path_, "write attribute rows_per_rank",
         [&] { write_attribute_array(file, name, "rows_per_rank", per_rank.data(), size, false, path_); });
}

void H5Writer::write_rows_by_gid(const std::string& name, const std::vector<std::int64_t>& gids, const double* values,
                                 int ncols) {
  rows_by_gid_impl(name, gids, values, ncols);
}
void H5Writer::write_rows_by_gid(const std::string& name, const std::vector<std::int64_t>& gids,
                                 const std::int64_t* values, int ncols) {
  rows_by_gid_impl(name, gids, values, ncols);
}
void H5Writer::write_concat(const std::string& name, const double* values, std::size_t n, int ncols) {
  concat_impl(name, values, n, ncols);
}
void H5Writer::write_concat(const std::string& name, const std::int64_t* values, std::size_t n, int ncols) {
  concat_impl(name, values, n, ncols);
}
void H5Writer::write_concat(const std::string& name, const std::int32_t* values, std::size_t n, int ncols) {
  concat_impl(name, values, n, ncols);
}

void H5Writer::attribute(const std::string& name, double value, const std::string& object) {
  if (!state_) throw std::logic_error("H5Writer: '" + path_ + "' is closed");
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  if (!same_on_all_ranks(comm_, bits))
    throw std::invalid_argument("H5Writer::attribute(" + name + "): ranks passed different values");
  before_write();
  agreed(comm_, path_, "write attribute " + name,
         [&] { write_attribute_array(state_->file.get(), object, name, &value, 1, true, path_); });
}

void H5Writer::attribute(const std::string& name, std::int64_t value, const std::string& object) {
  if (!state_) throw std::logic_error("H5Writer: '" + path_ + "' is closed");
  if (!same_on_all_ranks(comm_, static_cast<std::uint64_t>(value)))
    throw std::invalid_argument("H5Writer::attribute(" + name + "): ranks passed different values");
  before_write();
  agreed(comm_, path_, "write attribute " + name,
         [&] { write_attribute_array(state_->file.get(), object, name, &value, 1, true, path_); });
}

void H5Writer::attribute(const std::string& name, const std::string& value, const std::string& object) {
  if (!state_) throw std::logic_error("H5Writer: '" + path_ + "' is closed");
  std::string root_value = value;
  int length = static_cast<int>(value.size());
  MPI_Bcast(&length, 1, MPI_INT, 0, comm_);
  root_value.resize(length);
  MPI_Bcast(root_value.data(), length, MPI_CHAR, 0, comm_);
  if (!all_true(comm_, root_value == value))
    throw std::invalid_argument("H5Writer::attribute(" + name + "): ranks passed different values");
  hid_t file = state_->file.get();
  before_write();
  agreed(comm_, path_, "write attribute " + name, [&] {
    Handle obj = open_or_create_group(file, object, path_);
    if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
    Handle type = checked(H5Tcopy(H5T_C_S1), H5Tclose, path_, "H5Tcopy");
    H5Tset_size(type.get(), std::max<std::size_t>(1, value.size()));
    H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
    Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, path_, "H5Screate");
    Handle attr = checked(H5Acreate2(obj.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                          H5Aclose, path_, "create attribute " + name);
    std::string padded = value.empty() ? std::string(1, '\0') : value;
    check_status(H5Awrite(attr.get(), type.get(), padded.data()), path_, "write attribute " + name);
  });
}

// ------------------------------------------------------------------------------- H5Reader

H5Reader::H5Reader(MPI_Comm comm, std::string path) : path_(std::move(path)) {
  MPI_Comm_dup(comm, &comm_);
  int exists = 0;
  if (comm_rank(comm_) == 0) exists = std::filesystem::is_regular_file(path_) ? 1 : 0;
  MPI_Bcast(&exists, 1, MPI_INT, 0, comm_);
  try {
    if (!exists) throw InputError("HDF5 file '" + path_ + "': no such file");
    state_ = open_state(comm_, path_, /*create=*/false);
    std::error_code ec;
    state_->file_bytes = std::filesystem::file_size(path_, ec);
  } catch (...) {
    MPI_Comm_free(&comm_);
    throw;
  }
}

H5Reader::~H5Reader() {
  state_.reset();
  MPI_Comm_free(&comm_);
}

bool H5Reader::has_dataset(const std::string& name) const {
  if (!link_exists(state_->file.get(), name)) return false;
  hid_t obj = H5Oopen(state_->file.get(), name.c_str(), H5P_DEFAULT);
  if (obj < 0) return false;
  const bool is_dataset = H5Iget_type(obj) == H5I_DATASET;
  H5Oclose(obj);
  return is_dataset;
}

bool H5Reader::has_attribute(const std::string& name, const std::string& object) const {
  if (object != "/" && !link_exists(state_->file.get(), object)) return false;
  return H5Aexists_by_name(state_->file.get(), object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

std::vector<std::uint64_t> H5Reader::shape(const std::string& name) const {
  if (!has_dataset(name)) throw InputError("HDF5 file '" + path_ + "': missing dataset " + name);
  Handle ds = checked(H5Dopen2(state_->file.get(), name.c_str(), H5P_DEFAULT), H5Dclose, path_, "open dataset " + name,
                      Side::read);
  Handle space = checked(H5Dget_space(ds.get()), H5Sclose, path_, "H5Dget_space", Side::read);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(std::max(rank, 0));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return {dims.begin(), dims.end()};
}

template <class T>
std::vector<T> H5Reader::read_all(const std::string& name) const {
  const auto dims = shape(name);  // throws if missing
  // A damaged file can claim any extent: refuse more values than the file could hold
  // instead of trying to allocate them (counted in double: the product may overflow).
  double claimed = 1.0;
  for (auto d : dims) claimed *= static_cast<double>(d);
  if (claimed * sizeof(T) > static_cast<double>(state_->file_bytes))
    throw InputError("HDF5 file '" + path_ + "': dataset " + name + " claims " + std::to_string(claimed) +
                     " values, more than the file's " + std::to_string(state_->file_bytes) + " bytes hold");
  std::uint64_t count = 1;
  for (auto d : dims) count *= d;
  std::vector<T> out(count);
  if (count == 0) return out;
  Handle ds = checked(H5Dopen2(state_->file.get(), name.c_str(), H5P_DEFAULT), H5Dclose, path_, "open dataset " + name,
                      Side::read);
  // Every rank reads the whole dataset (collective; fine up to N ~ 1e5 particles).
  check_status(H5Dread(ds.get(), native_type<T>(), H5S_ALL, H5S_ALL, state_->dxpl.get(), out.data()), path_,
               "read dataset " + name, Side::read);
  return out;
}

template <class T>
std::vector<T> H5Reader::read_rows(const std::string& name, const std::vector<std::int64_t>& gids) const {
  const auto dims = shape(name);
  const std::size_t ncols = dims.size() > 1 ? dims[1] : 1;
  const auto all = read_all<T>(name);
  std::vector<T> out;
  out.reserve(gids.size() * ncols);
  for (std::int64_t g : gids) {
    if (g < 0 || static_cast<std::uint64_t>(g) >= dims.at(0))
      throw InputError("HDF5 file '" + path_ + "': dataset " + name + " has no row " + std::to_string(g));
    out.insert(out.end(), all.begin() + g * ncols, all.begin() + (g + 1) * ncols);
  }
  return out;
}

std::vector<std::int64_t> H5Reader::rows_per_rank(const std::string& name) const {
  if (!has_attribute("rows_per_rank", name))
    throw InputError("HDF5 file '" + path_ + "': dataset " + name + " has no attribute rows_per_rank");
  Handle attr = checked(H5Aopen_by_name(state_->file.get(), name.c_str(), "rows_per_rank", H5P_DEFAULT, H5P_DEFAULT),
                        H5Aclose, path_, "open attribute " + name + ":rows_per_rank", Side::read);
  Handle space = checked(H5Aget_space(attr.get()), H5Sclose, path_, "H5Aget_space", Side::read);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0 || static_cast<double>(n) * sizeof(std::int64_t) > static_cast<double>(state_->file_bytes))
    throw InputError("HDF5 file '" + path_ + "': attribute " + name + ":rows_per_rank is damaged");
  std::vector<std::int64_t> out(static_cast<std::size_t>(n));
  check_status(H5Aread(attr.get(), H5T_NATIVE_INT64, out.data()), path_, "read rows_per_rank", Side::read);
  return out;
}

template <class T>
std::vector<T> H5Reader::read_own_rows(const std::string& name) const {
  const auto per_rank = rows_per_rank(name);
  const int size = comm_size(comm_), rank = comm_rank(comm_);
  if (static_cast<int>(per_rank.size()) != size)
    throw InputError("HDF5 file '" + path_ + "': dataset " + name + " was written on " +
                     std::to_string(per_rank.size()) + " ranks, read on " + std::to_string(size));
  const auto dims = shape(name);
  const std::size_t ncols = dims.size() > 1 ? dims[1] : 1;
  // The rows per rank must add up to the dataset's rows, or the slices below would leave it.
  std::int64_t total = 0;
  for (std::int64_t n : per_rank) total = n >= 0 && total >= 0 ? total + n : -1;
  if (dims.empty() || total != static_cast<std::int64_t>(dims[0]))
    throw InputError("HDF5 file '" + path_ + "': dataset " + name + ": rows_per_rank does not add up to its rows");
  std::int64_t offset = 0;
  for (int r = 0; r < rank; ++r) offset += per_rank[r];
  const auto all = read_all<T>(name);
  return std::vector<T>(all.begin() + offset * ncols, all.begin() + (offset + per_rank[rank]) * ncols);
}

std::vector<double> H5Reader::read_double(const std::string& n) const { return read_all<double>(n); }
std::vector<std::int64_t> H5Reader::read_int64(const std::string& n) const { return read_all<std::int64_t>(n); }
std::vector<std::int32_t> H5Reader::read_int32(const std::string& n) const { return read_all<std::int32_t>(n); }
std::vector<double> H5Reader::read_rows_double(const std::string& n, const std::vector<std::int64_t>& g) const {
  return read_rows<double>(n, g);
}
std::vector<std::int64_t> H5Reader::read_rows_int64(const std::string& n, const std::vector<std::int64_t>& g) const {
  return read_rows<std::int64_t>(n, g);
}
std::vector<double> H5Reader::read_own_rows_double(const std::string& n) const { return read_own_rows<double>(n); }
std::vector<std::int64_t> H5Reader::read_own_rows_int64(const std::string& n) const {
  return read_own_rows<std::int64_t>(n);
}

namespace {
Handle open_attribute(hid_t file, const std::string& fname, const std::string& object, const std::string& name,
                      bool exists) {
  if (!exists) throw InputError("HDF5 file '" + fname + "': missing attribute " + object + ":" + name);
  return checked(H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose, fname,
                 "open attribute " + object + ":" + name, Side::read);
}
}  // namespace

double H5Reader::attribute_double(const std::string& name, const std::string& object) const {
  Handle attr = open_attribute(state_->file.get(), path_, object, name, has_attribute(name, object));
  double value = 0.0;
  check_status(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value), path_, "read attribute " + name, Side::read);
  return value;
}

std::int64_t H5Reader::attribute_int64(const std::string& name, const std::string& object) const {
  Handle attr = open_attribute(state_->file.get(), path_, object, name, has_attribute(name, object));
  std::int64_t value = 0;
  check_status(H5Aread(attr.get(), H5T_NATIVE_INT64, &value), path_, "read attribute " + name, Side::read);
  return value;
}

std::string H5Reader::attribute_string(const std::string& name, const std::string& object) const {
  Handle attr = open_attribute(state_->file.get(), path_, object, name, has_attribute(name, object));
  Handle type = checked(H5Aget_type(attr.get()), H5Tclose, path_, "H5Aget_type", Side::read);
  if (H5Tget_class(type.get()) != H5T_STRING)
    throw InputError("HDF5 file '" + path_ + "': attribute " + name + " is not a string");
  if (H5Tis_variable_str(type.get()) > 0) {  // e.g. written by h5py
    Handle memtype = checked(H5Tcopy(H5T_C_S1), H5Tclose, path_, "H5Tcopy", Side::read);
    H5Tset_size(memtype.get(), H5T_VARIABLE);
    char* text = nullptr;
    check_status(H5Aread(attr.get(), memtype.get(), &text), path_, "read attribute " + name, Side::read);
    std::string value = text != nullptr ? text : "";
    H5free_memory(text);
    return value;
  }
  std::string buffer(H5Tget_size(type.get()), '\0');
  check_status(H5Aread(attr.get(), type.get(), buffer.data()), path_, "read attribute " + name, Side::read);
  return buffer.substr(0, buffer.find('\0'));
}

}  // namespace jamflow::io
