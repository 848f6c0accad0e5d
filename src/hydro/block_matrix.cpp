// The distributed R_FU: structure, preallocation and block writes (docs/method.md section 2.4;
// docs/solver.md, "Matrix layout").
#include "jamflow/hydro/block_matrix.hpp"

#include <algorithm>
#include <cstring>
#include <optional>

#include "petsc_check.hpp"
#include "vec_copy.hpp"

namespace jamflow::hydro {
namespace {

bool type_contains(const char* type, const char* part) { return type != nullptr && std::strstr(type, part) != nullptr; }

// AIJ-family types (aij, seqaij, mpiaij, aijcusparse, ...), but not baij/sbaij.
bool is_aij_type(const char* type) { return type_contains(type, "aij") && !type_contains(type, "baij"); }

std::vector<std::vector<PetscInt>> sorted_unique(const std::vector<std::vector<PetscInt>>& rows) {
  std::vector<std::vector<PetscInt>> out(rows);
  for (auto& r : out) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  return out;
}

bool any_rank(MPI_Comm comm, bool here) {
  int local = here ? 1 : 0, global = 0;
  MPI_Allreduce(&local, &global, 1, MPI_INT, MPI_MAX, comm);
  return global != 0;
}

// The parts of this rank's rows that a (Seq/MPI)BAIJ matrix stores: the diagonal part (local
// columns) and, for MPIBAIJ, the off-diagonal part with its sorted global columns (garray).
struct BaijParts {
  Mat diagonal = nullptr, off_diagonal = nullptr;
  const PetscInt* garray = nullptr;
};

std::optional<BaijParts> baij_parts(Mat m) {
  MatType type = nullptr;
  JF_PETSC(MatGetType(m, &type));
  BaijParts p;
  if (std::strcmp(type, MATSEQBAIJ) == 0) {
    p.diagonal = m;
    return p;
  }
  if (std::strcmp(type, MATMPIBAIJ) == 0) {
    JF_PETSC(MatMPIBAIJGetSeqBAIJ(m, &p.diagonal, &p.off_diagonal, &p.garray));
    return p;
  }
  return std::nullopt;
}

// Block-compressed row pointers and columns of a SeqBAIJ part.
class BlockPattern {
 public:
  explicit BlockPattern(Mat m) : m_(m) {
    JF_PETSC(MatGetRowIJ(m_, 0, PETSC_FALSE, PETSC_TRUE, &n_, &ia_, &ja_, &done_));
  }
  ~BlockPattern() {
    if (done_) MatRestoreRowIJ(m_, 0, PETSC_FALSE, PETSC_TRUE, &n_, &ia_, &ja_, &done_);
  }
  BlockPattern(const BlockPattern&) = delete;
  BlockPattern& operator=(const BlockPattern&) = delete;
  bool ok() const { return done_ == PETSC_TRUE; }
  PetscInt rows() const { return n_; }
  PetscInt begin(PetscInt r) const { return ia_[r]; }
  PetscInt end(PetscInt r) const { return ia_[r + 1]; }
  PetscInt column(PetscInt k) const { return ja_[k]; }

 private:
  Mat m_;
  PetscInt n_ = 0;
  const PetscInt *ia_ = nullptr, *ja_ = nullptr;
  PetscBool done_ = PETSC_FALSE;
};

}  // namespace

BlockMatrix::BlockMatrix(MPI_Comm comm, const std::string& options_prefix) : comm_(comm), prefix_(options_prefix) {}

BlockMatrix::~BlockMatrix() { MatDestroy(&matrix_); }  // destructors must not throw: code ignored

void BlockMatrix::require_structure(const char* caller) const {
  if (matrix_ == nullptr) throw std::logic_error(std::string(caller) + ": call set_structure first");
}

std::string BlockMatrix::type() const {
  if (matrix_ == nullptr) return "none";
  MatType type = nullptr;
  JF_PETSC(MatGetType(matrix_, &type));
  return type ? type : "unknown";
}

void BlockMatrix::check_structure(PetscInt n_local, PetscInt first, const std::vector<std::vector<PetscInt>>& columns,
                                  PetscInt& n_global) const {
  if (n_local < 0 || static_cast<std::size_t>(n_local) != columns.size()) {
    throw std::invalid_argument("BlockMatrix::set_structure: n_local_blocks (" + std::to_string(n_local) +
                                ") must be >= 0 and equal the number of column lists (" +
                                std::to_string(columns.size()) + ")");
  }
  PetscInt expected_first = 0;
  MPI_Exscan(&n_local, &expected_first, 1, MPIU_INT, MPI_SUM, comm_);
  int rank = 0;
  MPI_Comm_rank(comm_, &rank);
  if (rank == 0) expected_first = 0;  // MPI_Exscan leaves rank 0's result undefined
  MPI_Allreduce(&n_local, &n_global, 1, MPIU_INT, MPI_SUM, comm_);
  if (any_rank(comm_, first != expected_first)) {
    throw std::invalid_argument(
        "BlockMatrix::set_structure: first_global_block must equal the number "
        "of blocks on lower ranks (rank " +
        std::to_string(rank) + ": got " + std::to_string(first) + ", expected " + std::to_string(expected_first) + ")");
  }
  int bad_row = -1;
  for (PetscInt r = 0; r < n_local && bad_row < 0; ++r) {
    const auto& c = columns[r];
    if (!std::binary_search(c.begin(), c.end(), first + r) || c.front() < 0 || c.back() >= n_global) bad_row = r;
  }
  if (any_rank(comm_, bad_row >= 0)) {
    throw std::invalid_argument(
        "BlockMatrix::set_structure: every block row must contain its diagonal "
        "and only columns in [0, " +
        std::to_string(n_global) + ")" +
        (bad_row >= 0 ? " (rank " + std::to_string(rank) + ", local row " + std::to_string(bad_row) + ")"
                      : std::string()));
  }
}

StructureChange BlockMatrix::set_structure(PetscInt n_local_blocks, PetscInt first_global_block,
                                           const std::vector<std::vector<PetscInt>>& columns_per_local_row) {
  auto columns = sorted_unique(columns_per_local_row);
  PetscInt n_global = 0;
  check_structure(n_local_blocks, first_global_block, columns, n_global);
  const bool same_here = matrix_ != nullptr && n_local_blocks == n_local_blocks_ &&
                         first_global_block == first_block_ && columns == structure_;
  StructureChange change;
  change.rebuilt = any_rank(comm_, !same_here);
  if (!change.rebuilt) return change;
  change.sizes_changed = any_rank(comm_, n_local_blocks != n_local_blocks_ || n_global != n_global_blocks_);
  n_local_blocks_ = n_local_blocks;
  n_global_blocks_ = n_global;
  first_block_ = first_global_block;
  structure_ = std::move(columns);
  row_offset_.assign(1, 0);
  for (const auto& c : structure_) row_offset_.push_back(row_offset_.back() + c.size());
  JF_PETSC(MatDestroy(&matrix_));  // a solver holding it keeps its reference until it lets go
  build();
  assemblies_at_build_ = assemblies_;
  assembling_ = false;
  ++structure_builds_;
  return change;
}

void BlockMatrix::build() {
  const PetscInt local_rows = kBlockSize * n_local_blocks_;
  JF_PETSC(MatCreate(comm_, &matrix_));
  JF_PETSC(MatSetSizes(matrix_, local_rows, local_rows, PETSC_DETERMINE, PETSC_DETERMINE));
  JF_PETSC(MatSetBlockSize(matrix_, kBlockSize));
  // BAIJ by default: fastest assembly and SpMV, and bjacobi+ICC(0) works on it (docs/solver.md);
  // -<prefix>mat_type aij for gamg/ml/mumps/cholmod, sbaij for mumps cholesky.
  JF_PETSC(MatSetType(matrix_, MATBAIJ));
  if (!prefix_.empty()) JF_PETSC(MatSetOptionsPrefix(matrix_, prefix_.c_str()));
  JF_PETSC(MatSetFromOptions(matrix_));
  MatType type = nullptr;
  JF_PETSC(MatGetType(matrix_, &type));
  is_sbaij_ = type_contains(type, "sbaij");
  preallocate();
  // Each rank adds only its own rows: assembly needs no stash communication.
  JF_PETSC(MatSetOption(matrix_, MAT_NO_OFF_PROC_ENTRIES, PETSC_TRUE));
  insert_structural_zeros();
  map_direct_targets();
  // From now on the pattern is fixed: a block outside it is an error, not a reallocation.
  JF_PETSC(MatSetOption(matrix_, MAT_NEW_NONZERO_LOCATION_ERR, PETSC_TRUE));
  // MAT_SPD errors on BAIJ (docs/solver.md): there, symmetric + eternal.
  JF_PETSC(MatSetOption(matrix_, MAT_SYMMETRIC, PETSC_TRUE));
  JF_PETSC(MatSetOption(matrix_, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
  if (is_aij_type(type)) JF_PETSC(MatSetOption(matrix_, MAT_SPD, PETSC_TRUE));
}

void BlockMatrix::preallocate() {
  // Exact preallocation in blocks; "diagonal" part = columns owned by this rank (square matrix,
  // same ownership for rows and columns). SBAIJ stores the upper triangle only.
  const PetscInt lo = first_block_, hi = first_block_ + n_local_blocks_;
  std::vector<PetscInt> dnz(n_local_blocks_, 0), onz(n_local_blocks_, 0);
  std::vector<PetscInt> dnzu(n_local_blocks_, 0), onzu(n_local_blocks_, 0);
  for (PetscInt r = 0; r < n_local_blocks_; ++r) {
    const PetscInt row = lo + r;
    for (PetscInt c : structure_[r]) {
      const bool diagonal_part = c >= lo && c < hi;
      (diagonal_part ? dnz : onz)[r]++;
      if (c >= row) (diagonal_part ? dnzu : onzu)[r]++;
    }
  }
  JF_PETSC(MatXAIJSetPreallocation(matrix_, kBlockSize, dnz.data(), onz.data(), dnzu.data(), onzu.data()));
  if (is_sbaij_) JF_PETSC(MatSetOption(matrix_, MAT_IGNORE_LOWER_TRIANGULAR, PETSC_TRUE));
}

void BlockMatrix::insert_structural_zeros() {
  // Zero blocks fix the full nonzero pattern once, so that later assemblies may leave some
  // blocks out (a pair switched off) without changing the structure.
  const Block6 zero{};
  for (PetscInt r = 0; r < n_local_blocks_; ++r) {
    const PetscInt row = first_block_ + r;
    for (PetscInt c : structure_[r]) {
      if (is_sbaij_ && c < row) continue;
      JF_PETSC(MatSetValuesBlocked(matrix_, 1, &row, 1, &c, zero.data(), INSERT_VALUES));
    }
  }
  JF_PETSC(MatAssemblyBegin(matrix_, MAT_FINAL_ASSEMBLY));
  JF_PETSC(MatAssemblyEnd(matrix_, MAT_FINAL_ASSEMBLY));
}

void BlockMatrix::map_direct_targets() {
  // MatSetValuesBlocked costs about as much per block as computing it (a column search and a
  // transposed copy per block; more on MPIBAIJ, which copies each block once more), and on two
  // ranks it took as long per step as on one (bench/results/direct_assembly/). The pattern
  // is fixed once the structural zeros are in, so every structure slot has a fixed place in
  // BAIJ's value arrays: found here once, written directly by assemble_all.
  direct_ok_ = false;
  direct_targets_.clear();
  const auto parts = baij_parts(matrix_);
  if (!parts) return;
  std::optional<BlockPattern> diag, off;
  diag.emplace(parts->diagonal);
  if (parts->off_diagonal) off.emplace(parts->off_diagonal);
  if (!diag->ok() || diag->rows() != n_local_blocks_ || (off && (!off->ok() || off->rows() != n_local_blocks_))) return;
  const PetscInt lo = first_block_, hi = first_block_ + n_local_blocks_;
  direct_targets_.reserve(structure_blocks());
  for (PetscInt r = 0; r < n_local_blocks_; ++r) {
    PetscInt d = diag->begin(r), o = off ? off->begin(r) : 0;
    for (PetscInt c : structure_[r]) {  // sorted, like both parts' columns
      if (c >= lo && c < hi) {
        if (d >= diag->end(r) || diag->column(d) != c - lo) return;
        direct_targets_.push_back({false, d++});
      } else {
        if (!off || o >= off->end(r) || parts->garray[off->column(o)] != c) return;
        direct_targets_.push_back({true, o++});
      }
    }
    // Every stored block is a structure slot, so writing all slots overwrites the whole row.
    if (d != diag->end(r) || (off && o != off->end(r))) return;
  }
  direct_ok_ = true;
}

void BlockMatrix::begin_assembly() {
  require_structure("BlockMatrix::begin_assembly");
  JF_PETSC(MatZeroEntries(matrix_));
  assembling_ = true;
}

void BlockMatrix::add_block(PetscInt global_row_block, PetscInt global_col_block, const Block6& block) {
  if (!assembling_) throw std::logic_error("BlockMatrix::add_block: call begin_assembly first");
  const PetscInt r = global_row_block - first_block_;
  if (r < 0 || r >= n_local_blocks_) {
    throw std::out_of_range("BlockMatrix::add_block: row block " + std::to_string(global_row_block) +
                            " is not owned by this rank (owned: [" + std::to_string(first_block_) + ", " +
                            std::to_string(first_block_ + n_local_blocks_) + "))");
  }
  // Checked here because PETSc silently drops unknown off-process columns of an assembled MPIBAIJ.
  const auto& cols = structure_[r];
  if (!std::binary_search(cols.begin(), cols.end(), global_col_block)) {
    throw std::out_of_range("BlockMatrix::add_block: block (" + std::to_string(global_row_block) + ", " +
                            std::to_string(global_col_block) + ") is not in the declared structure");
  }
  if (is_sbaij_ && global_col_block < global_row_block) return;  // lower triangle not stored
  JF_PETSC(MatSetValuesBlocked(matrix_, 1, &global_row_block, 1, &global_col_block, block.data(), ADD_VALUES));
}

void BlockMatrix::end_assembly() {
  if (!assembling_) throw std::logic_error("BlockMatrix::end_assembly: call begin_assembly first");
  JF_PETSC(MatAssemblyBegin(matrix_, MAT_FINAL_ASSEMBLY));
  JF_PETSC(MatAssemblyEnd(matrix_, MAT_FINAL_ASSEMBLY));
  assembling_ = false;
  ++assemblies_;
}

std::size_t BlockMatrix::structure_slot(PetscInt global_row_block, PetscInt global_col_block) const {
  const PetscInt r = global_row_block - first_block_;
  if (r < 0 || r >= n_local_blocks_)
    throw std::out_of_range("BlockMatrix::structure_slot: row block " + std::to_string(global_row_block) +
                            " is not owned by this rank");
  const auto& cols = structure_[r];
  const auto it = std::lower_bound(cols.begin(), cols.end(), global_col_block);
  if (it == cols.end() || *it != global_col_block)
    throw std::out_of_range("BlockMatrix::structure_slot: block (" + std::to_string(global_row_block) + ", " +
                            std::to_string(global_col_block) + ") is not in the declared structure");
  return row_offset_[r] + static_cast<std::size_t>(it - cols.begin());
}

std::size_t BlockMatrix::structure_blocks() const { return row_offset_.empty() ? 0 : row_offset_.back(); }

void BlockMatrix::assemble_all(const std::vector<double>& values) {
  require_structure("BlockMatrix::assemble_all");
  if (values.size() != kBlockSize * kBlockSize * structure_blocks())
    throw std::invalid_argument("BlockMatrix::assemble_all: expected 36 values per structure block");
  if (direct_ok_)
    write_values_directly(values);
  else
    set_values_blocked(values);
  assembling_ = true;
  end_assembly();  // bumps the matrix state (the PC refreshes) and keeps PETSc's bookkeeping
}

void BlockMatrix::write_values_directly(const std::vector<double>& values) {
  const auto parts = baij_parts(matrix_);
  MatScalar* part_values[2] = {nullptr, nullptr};
  JF_PETSC(MatSeqBAIJGetArray(parts->diagonal, &part_values[0]));
  if (parts->off_diagonal) JF_PETSC(MatSeqBAIJGetArray(parts->off_diagonal, &part_values[1]));
  for (std::size_t k = 0; k < direct_targets_.size(); ++k) {
    const StoredBlock& t = direct_targets_[k];
    const double* src = values.data() + 36 * k;                           // row-major
    MatScalar* dst = part_values[t.off_diagonal ? 1 : 0] + 36 * t.index;  // BAIJ: column-major
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) dst[j * 6 + i] = src[i * 6 + j];
  }
  JF_PETSC(MatSeqBAIJRestoreArray(parts->diagonal, &part_values[0]));
  if (parts->off_diagonal) JF_PETSC(MatSeqBAIJRestoreArray(parts->off_diagonal, &part_values[1]));
}

void BlockMatrix::set_values_blocked(const std::vector<double>& values) {
  // One call per block row, every stored block overwritten: no zeroing, no searches.
  // MatSetValuesBlocked takes the block row as one dense row-major 6 x 6n array.
  std::vector<double> row_values;
  for (PetscInt r = 0; r < n_local_blocks_; ++r) {
    const PetscInt row = first_block_ + r;
    const auto& cols = structure_[r];
    std::size_t first = 0;
    if (is_sbaij_)  // only the upper triangle is stored
      first = static_cast<std::size_t>(std::lower_bound(cols.begin(), cols.end(), row) - cols.begin());
    const std::size_t n = cols.size() - first;
    row_values.resize(36 * n);
    for (std::size_t b = 0; b < n; ++b) {
      const double* blk = values.data() + 36 * (row_offset_[r] + first + b);
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) row_values[i * 6 * n + 6 * b + j] = blk[i * 6 + j];
    }
    JF_PETSC(MatSetValuesBlocked(matrix_, 1, &row, static_cast<PetscInt>(n), cols.data() + first, row_values.data(),
                                 INSERT_VALUES));
  }
}

void BlockMatrix::multiply(const double* x_local, double* y_local) const {
  require_structure("BlockMatrix::multiply");
  Vec x = nullptr, y = nullptr;
  JF_PETSC(MatCreateVecs(matrix_, &x, &y));
  detail::copy_into_vec(x_local, x);
  JF_PETSC(MatMult(matrix_, x, y));
  detail::copy_from_vec(y, y_local);
  JF_PETSC(VecDestroy(&x));
  JF_PETSC(VecDestroy(&y));
}

}  // namespace jamflow::hydro
