// Atomic text output: write "<path>.tmp", fflush + fsync, rename (docs/output-formats.md).
#include "jamflow/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "jamflow/input_error.hpp"

namespace jamflow::io {
namespace {

std::runtime_error io_error(const std::string& what, const std::string& path) {
  return std::runtime_error(what + " '" + path + "': " + std::strerror(errno));
}

/// fsync the directory holding `path` so that the rename itself survives a power cut.
void sync_parent_directory(const std::string& path) {
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // best effort: some file systems do not allow opening directories
  ::fsync(fd);
  ::close(fd);
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::string join_csv_line(const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    if (k > 0) line += ',';
    line += cells[k];
  }
  return line;
}

void check_cell(const std::string& cell, const std::string& path) {
  if (cell.find_first_of(",\n\r") != std::string::npos)
    throw std::invalid_argument("AtomicCsvTable '" + path + "': cell '" + cell + "' contains ',' or a newline");
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw io_error("cannot create", tmp);
  const bool written = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const bool flushed = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!(written && flushed && closed)) {
    std::remove(tmp.c_str());
    throw io_error("cannot write", tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw io_error("cannot rename " + tmp + " to", path);
  }
  sync_parent_directory(path);
}

void ensure_directory(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return;
  if (std::filesystem::exists(path, ec))
    throw std::runtime_error("ensure_directory: '" + path + "' exists and is not a directory");
  std::filesystem::create_directories(path, ec);
  // Another rank may have created it concurrently: only fail if it is still missing.
  if (!std::filesystem::is_directory(path))
    throw std::runtime_error("ensure_directory: cannot create '" + path + "': " + ec.message());
}

int remove_stale_temporaries(const std::string& dir) {
  auto temporary = [](const std::string& name) {
    auto ends = [&](const std::string& tail) {
      return name.size() > tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0;
    };
    return ends(".tmp") || ends(".tmp.room");
  };
  int removed = 0;
  for (const std::string& d : {dir, dir + "/snapshots"}) {
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(d, ec)) {
      std::error_code ignored;
      if (entry.is_regular_file(ignored) && temporary(entry.path().filename().string()) &&
          std::filesystem::remove(entry.path(), ignored))
        ++removed;
    }
  }
  return removed;
}

std::string format_double_exact(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

AtomicCsvTable::AtomicCsvTable(std::string path, std::vector<std::string> header)
    : path_(std::move(path)), header_(std::move(header)) {
  if (header_.empty()) throw std::invalid_argument("AtomicCsvTable '" + path_ + "': empty header");
  for (const auto& h : header_) check_cell(h, path_);
}

namespace {

/// The whole cell as a number ("nan" included: rows hold NaN viscosities at rest); false if not.
bool parse_cell(const std::string& cell, double& value) {
  char* end = nullptr;
  value = std::strtod(cell.c_str(), &end);
  return !cell.empty() && end == cell.c_str() + cell.size();
}

}  // namespace

AtomicCsvTable AtomicCsvTable::resume(std::string path, std::vector<std::string> header,
                                      double keep_up_to_first_column) {
  AtomicCsvTable table(std::move(path), std::move(header));
  std::ifstream in(table.path_);
  if (!in) return table;
  // The table being continued is input like any other: a damaged one is refused by line.
  const std::string where = "table '" + table.path_ + "'";
  std::string line;
  if (!std::getline(in, line) || split_csv_line(line) != table.header_)
    throw InputError(where + ":1: header differs from the expected '" + join_csv_line(table.header_) + "'");
  for (std::size_t number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    auto cells = split_csv_line(line);
    if (cells.size() != table.header_.size())
      throw InputError(where + ":" + std::to_string(number) + ": " + std::to_string(cells.size()) +
                       " cells, expected " + std::to_string(table.header_.size()));
    double first = 0.0;
    if (!parse_cell(cells.front(), first))
      throw InputError(where + ":" + std::to_string(number) + ": '" + cells.front() + "' is not a number");
    if (first > keep_up_to_first_column) break;
    table.rows_.push_back(std::move(cells));
  }
  return table;
}

void AtomicCsvTable::append_row(const std::vector<double>& values) {
  std::vector<std::string> cells;
  cells.reserve(values.size());
  for (double v : values) cells.push_back(format_double_exact(v));
  append_row_text(cells);
}

void AtomicCsvTable::append_row_text(const std::vector<std::string>& cells) {
  if (cells.size() != header_.size())
    throw std::invalid_argument("AtomicCsvTable::append_row '" + path_ + "': got " + std::to_string(cells.size()) +
                                " cells, header has " + std::to_string(header_.size()));
  for (const auto& c : cells) check_cell(c, path_);
  rows_.push_back(cells);
  flush();
}

void AtomicCsvTable::flush() const {
  std::string text = join_csv_line(header_) + '\n';
  for (const auto& r : rows_) text += join_csv_line(r) + '\n';
  write_file_atomically(path_, text);
}

}  // namespace jamflow::io
