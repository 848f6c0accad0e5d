#pragma once
// Crash-safe text output (docs/output-formats.md, "Atomic writing"): a file under its final
// name is always complete, because it only ever appears there through rename(2) of a fully
// written and fsync'ed temporary "<path>.tmp" in the same directory.
#include <string>
#include <vector>

namespace jamflow::io {

/// Writes `content` to path + ".tmp", flushes and fsyncs it, then renames it to `path`
/// (atomic on POSIX within one file system). Throws std::runtime_error naming the path.
void write_file_atomically(const std::string& path, const std::string& content);

/// Creates `path` and its parents if missing (no-op if it exists as a directory).
/// Throws std::runtime_error if it cannot, or if `path` exists and is not a directory.
void ensure_directory(const std::string& path);

/// Removes the writers' temporaries that a killed run left in `dir` and `dir`/snapshots:
/// files named "<name>.tmp" (text and HDF5) and "<name>.tmp.room" (the HDF5 writer's disk
/// reserve, docs/output-formats.md "Full disk"). Nothing under a final name is touched.
/// Returns how many were removed; a file that cannot be removed is left (the next write of
/// that name overwrites it).
int remove_stale_temporaries(const std::string& dir);

/// Shortest decimal text that reads back as exactly the same double ("%.17g").
std::string format_double_exact(double value);

/// A small CSV table (e.g. rheology.csv: one row per output interval) kept in memory and
/// rewritten atomically on every append_row / flush, so a killed run never leaves a
/// half-written line. Meant for files of at most some 1e5 rows.
class AtomicCsvTable {
 public:
  /// Starts a new table (the file is written on the first append_row/flush).
  AtomicCsvTable(std::string path, std::vector<std::string> header);

  /// Re-opens an existing table (restart from a checkpoint): reads header and rows from
  /// `path`; the header must equal `header`, every row have its cells and a number first
  /// (else jamflow::InputError naming the file and line). If the file does not exist,
  /// starts empty. Rows whose first column exceeds `keep_up_to_first_column` (e.g. strain
  /// beyond the checkpoint) are dropped.
  static AtomicCsvTable resume(std::string path, std::vector<std::string> header, double keep_up_to_first_column);

  /// Appends one row of numbers (written with format_double_exact) and rewrites the file.
  /// Throws std::invalid_argument if values.size() != header size.
  void append_row(const std::vector<double>& values);
  /// Appends one row of pre-formatted cells (must not contain ',' or newlines).
  void append_row_text(const std::vector<std::string>& cells);
  /// Rewrites the file (header + all rows) atomically.
  void flush() const;

  const std::string& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }
  std::size_t n_rows() const { return rows_.size(); }
  const std::vector<std::string>& row(std::size_t i) const { return rows_.at(i); }

 private:
  std::string path_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace jamflow::io
