#pragma once
// Small parallel-HDF5 layer (C API, MPI-IO driver, collective transfers; see
// docs/output-formats.md) on which snapshots and checkpoints are built.
//
// Every member function is COLLECTIVE over the communicator given to the constructor:
// all ranks call it in the same order with the same name (and, for attributes, the same
// value). Dataset names are paths ("particles/position"); missing groups are created.
// Two row layouts exist for 2-D datasets (rows x ncols, row-major):
//   * by global id: row g holds the values of global id g; the ranks' gids together must be
//     a permutation of 0..N-1. The file does not depend on the rank count.
//   * concatenated: the ranks' rows in rank order; attribute "rows_per_rank" (int64 array)
//     on the dataset records how many rows each rank wrote.
#include <mpi.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace jamflow::io {

struct H5State;  // open handles (file, property lists), defined in h5_file.cpp

/// HDF5 prints its whole error stack to stderr at every failed call unless told not to;
/// jamflow reports a failure as one line of its own instead (with the stack's innermost
/// message). The command line switches the printing off once at start-up (and leaves it on
/// for `jamflow run --verbose`). Process-wide, like HDF5's own setting.
void set_hdf5_error_printing(bool on);

/// Creates `path` + ".tmp"; close() renames it to `path` after every rank has closed it.
/// Destroying a writer without close() (exception, early return) removes the temporary and
/// leaves any previous file under `path` untouched. A failed write (a full disk, a file-size
/// limit) is agreed on: every rank throws std::runtime_error together, naming the file and
/// HDF5's reason, and nothing appears under `path`.
class H5Writer {
 public:
  /// `before_write` (test seam, docs/testing.md "Fault injection"): called before the
  /// file's creation, each dataset and attribute write, the close and the rename.
  H5Writer(MPI_Comm comm, std::string path, std::function<void()> before_write = {});
  ~H5Writer();
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;

  /// Dataset (N x ncols), row = global id. values holds gids.size() rows of ncols entries.
  void write_rows_by_gid(const std::string& name, const std::vector<std::int64_t>& gids, const double* values,
                         int ncols);
  void write_rows_by_gid(const std::string& name, const std::vector<std::int64_t>& gids, const std::int64_t* values,
                         int ncols);
  /// Dataset (sum of rows x ncols) of the ranks' rows in rank order; values has
  /// n_local_rows * ncols entries. Writes attribute "rows_per_rank" on the dataset.
  void write_concat(const std::string& name, const double* values, std::size_t n_local_rows, int ncols);
  void write_concat(const std::string& name, const std::int64_t* values, std::size_t n_local_rows, int ncols);
  void write_concat(const std::string& name, const std::int32_t* values, std::size_t n_local_rows, int ncols);

  /// Scalar attribute on the object `object` ("/" = root group; a group is created if
  /// missing). All ranks must pass the same value (checked: std::invalid_argument).
  void attribute(const std::string& name, double value, const std::string& object = "/");
  void attribute(const std::string& name, std::int64_t value, const std::string& object = "/");
  void attribute(const std::string& name, const std::string& value, const std::string& object = "/");

  /// Collective: checks that `bytes` more can be written next to the file (rank 0 allocates
  /// them in a scratch file and frees them again: a full disk, a quota or a file-size limit
  /// fails here, as a clean std::runtime_error on every rank). Whatever fills the disk later
  /// makes a dataset write fail (agreed, as above); the close always has room, because rank 0
  /// keeps a small reserve allocated from the creation until the close (h5_file.cpp,
  /// kCloseReserve): a failed H5Fclose would crash HDF5 1.10 at MPI_Finalize.
  void check_room(std::uint64_t bytes);
  /// Closes the file and renames the temporary to the final path (collective).
  void close();
  /// Test hook: closes the HDF5 file but skips the rename, as a run killed just before it.
  void close_without_commit_for_testing();

  const std::string& path() const { return path_; }
  MPI_Comm comm() const { return comm_; }

 private:
  template <class T>
  void rows_by_gid_impl(const std::string& name, const std::vector<std::int64_t>& gids, const T* values, int ncols);
  template <class T>
  void concat_impl(const std::string& name, const T* values, std::size_t n_local_rows, int ncols);
  void close_file();
  bool close_file_checked();  ///< this rank's H5Fclose succeeded
  /// Collective: rank 0 allocates `bytes` in `<path>.tmp.room`, next to the reserve it may
  /// hold, and keeps the close's reserve (throws on every rank if they cannot be allocated).
  void reserve(std::uint64_t bytes);
  void release_reserve();  ///< rank 0: gives the reserve back (no-op elsewhere and when none)

  void before_write() const {
    if (before_write_) before_write_();
  }

  MPI_Comm comm_;
  std::string path_;
  std::unique_ptr<H5State> state_;
  bool committed_ = false;
  std::function<void()> before_write_;
  std::string reserve_path_;  ///< rank 0, while it holds the close's reserve
};

/// Opens an existing file read-only on every rank of `comm`. Reads are collective and
/// every rank receives the full arrays. A missing, empty, truncated or foreign file, and a
/// missing or unreadable dataset or attribute, are bad input: jamflow::InputError (one line
/// naming the file and the object, with HDF5's innermost message where it has one).
class H5Reader {
 public:
  H5Reader(MPI_Comm comm, std::string path);
  ~H5Reader();
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;

  bool has_dataset(const std::string& name) const;
  bool has_attribute(const std::string& name, const std::string& object = "/") const;
  /// Dimensions of a dataset (rows, cols; a 1-D dataset has one entry).
  std::vector<std::uint64_t> shape(const std::string& name) const;

  /// All entries, row-major.
  std::vector<double> read_double(const std::string& name) const;
  std::vector<std::int64_t> read_int64(const std::string& name) const;
  std::vector<std::int32_t> read_int32(const std::string& name) const;

  /// Rows `gids` (in that order) of a by-gid dataset, row-major.
  std::vector<double> read_rows_double(const std::string& name, const std::vector<std::int64_t>& gids) const;
  std::vector<std::int64_t> read_rows_int64(const std::string& name, const std::vector<std::int64_t>& gids) const;
  /// This rank's rows of a concatenated dataset written on the same number of ranks
  /// (std::runtime_error if the rank count differs from the writer's).
  std::vector<double> read_own_rows_double(const std::string& name) const;
  std::vector<std::int64_t> read_own_rows_int64(const std::string& name) const;
  /// The "rows_per_rank" attribute of a concatenated dataset.
  std::vector<std::int64_t> rows_per_rank(const std::string& name) const;

  double attribute_double(const std::string& name, const std::string& object = "/") const;
  std::int64_t attribute_int64(const std::string& name, const std::string& object = "/") const;
  std::string attribute_string(const std::string& name, const std::string& object = "/") const;

  const std::string& path() const { return path_; }

 private:
  template <class T>
  std::vector<T> read_all(const std::string& name) const;
  template <class T>
  std::vector<T> read_rows(const std::string& name, const std::vector<std::int64_t>& gids) const;
  template <class T>
  std::vector<T> read_own_rows(const std::string& name) const;

  MPI_Comm comm_;
  std::string path_;
  std::unique_ptr<H5State> state_;
};

}  // namespace jamflow::io
