#pragma once
// The distributed resistance matrix R_FU (6N x 6N, 6x6 blocks; docs/solver.md, "Matrix layout"):
// structure, exact preallocation and the writes of its blocks.
//
// Layout (docs/method.md section 2.4): the unknowns are ordered (U_1, Omega_1, U_2, Omega_2, ...),
// one 6-row block per particle; block row b is owned by the rank that owns particle b, and the
// ranks own contiguous ranges of block rows in rank order. The matrix is symmetric positive
// definite. This class knows nothing about lubrication: callers hand it 6x6 blocks addressed
// by global block indices. Member functions are collective over the communicator unless noted.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <petscmat.h>

#include "jamflow/hydro/petsc_errors.hpp"  // PetscCallError, thrown by every member

namespace jamflow::hydro {

// One 6x6 block, row-major. Rows: force (3), torque (3); columns: U (3), Omega (3).
using Block6 = std::array<double, 36>;
constexpr PetscInt kBlockSize = 6;

/// What a set_structure call changed (the same on every rank).
struct StructureChange {
  bool rebuilt = false;        ///< a new Mat (the pattern or the sizes changed)
  bool sizes_changed = false;  ///< local or global size changed on some rank
};

class BlockMatrix {
 public:
  /// -<prefix>mat_type (aij, sbaij, ...) is read from the options database.
  explicit BlockMatrix(MPI_Comm comm, const std::string& options_prefix = "");
  ~BlockMatrix();
  BlockMatrix(const BlockMatrix&) = delete;
  BlockMatrix& operator=(const BlockMatrix&) = delete;

  /// Declares the block sparsity pattern of this rank's block rows [first, first + n_local).
  /// columns_per_local_row[r] lists the global block columns of block row first + r and must
  /// include the diagonal; `first_global_block` must equal the sum of n_local over lower ranks
  /// (both checked, std::invalid_argument). An unchanged pattern keeps the Mat; otherwise it is
  /// rebuilt with exact preallocation and zero blocks over the whole pattern.
  StructureChange set_structure(PetscInt n_local_blocks, PetscInt first_global_block,
                                const std::vector<std::vector<PetscInt>>& columns_per_local_row);

  void begin_assembly();  ///< zeroes the values, keeps the nonzero structure
  /// Adds (ADD_VALUES) a 6x6 block; the row must be owned by this rank and the block part of
  /// the structure (std::out_of_range otherwise). Not collective.
  void add_block(PetscInt global_row_block, PetscInt global_col_block, const Block6& block);
  void end_assembly();

  /// Fast path for repeated assembly: the values of EVERY block of the structure, row by row
  /// in structure order (36 row-major doubles per block). structure_slot gives a block's index
  /// in that layout (not collective); callers compute their slots once per structure.
  std::size_t structure_slot(PetscInt global_row_block, PetscInt global_col_block) const;
  std::size_t structure_blocks() const;
  void assemble_all(const std::vector<double>& values);

  void multiply(const double* x_local, double* y_local) const;  ///< y = R x

  PetscInt local_size() const { return kBlockSize * n_local_blocks_; }
  PetscInt global_size() const { return kBlockSize * n_global_blocks_; }
  PetscInt first_block() const { return first_block_; }
  PetscInt local_blocks() const { return n_local_blocks_; }
  MPI_Comm comm() const { return comm_; }
  const std::string& options_prefix() const { return prefix_; }
  Mat handle() const { return matrix_; }  ///< the PETSc handle (do not destroy); null before set_structure
  std::string type() const;               ///< e.g. "mpibaij"; "none" before set_structure
  /// Completed assemblies since construction (a solve checks that it has seen the latest).
  long assemblies() const { return assemblies_; }
  bool assembled() const { return assemblies_ > assemblies_at_build_ && !assembling_; }
  int structure_builds() const { return structure_builds_; }
  /// Whether assemble_all writes straight into the (Seq/MPI)BAIJ storage instead of through
  /// MatSetValuesBlocked (other matrix types: always through PETSc).
  bool writes_values_directly() const { return direct_ok_; }
  /// Throws std::logic_error "<caller>: call set_structure first" before a structure exists.
  void require_structure(const char* caller) const;

 private:
  void check_structure(PetscInt n_local, PetscInt first, const std::vector<std::vector<PetscInt>>& columns,
                       PetscInt& n_global) const;
  void build();
  void preallocate();
  void insert_structural_zeros();
  void map_direct_targets();
  void write_values_directly(const std::vector<double>& values);
  void set_values_blocked(const std::vector<double>& values);

  MPI_Comm comm_;
  std::string prefix_;
  Mat matrix_ = nullptr;
  PetscInt n_local_blocks_ = 0;
  PetscInt n_global_blocks_ = 0;
  PetscInt first_block_ = 0;
  std::vector<std::vector<PetscInt>> structure_;  ///< sorted columns per local block row
  std::vector<std::size_t> row_offset_;           ///< first structure slot of every local block row
  /// For every structure slot, where BAIJ stores it: the diagonal (local columns) or
  /// off-diagonal part of this rank's rows, and the block's index in that part's value array.
  struct StoredBlock {
    bool off_diagonal = false;
    PetscInt index = 0;
  };
  std::vector<StoredBlock> direct_targets_;
  bool direct_ok_ = false;
  bool is_sbaij_ = false;
  bool assembling_ = false;
  long assemblies_ = 0;
  long assemblies_at_build_ = 0;
  int structure_builds_ = 0;
};

}  // namespace jamflow::hydro
