#pragma once
// Sparse linear least squares  min ‖A x − b‖₂  for the atmosphere fits.
//
//   spqr     SuiteSparseQR: multifrontal Householder QR of A (cholmod_sparse input, COLAMD
//            ordering), C = Qᵀb, then x = E·R⁻¹·C by back substitution on the sparse R. Backward
//            stable: the error grows with cond(A), not cond(A)².
//   cholmod  CHOLMOD Cholesky of the normal equations AᵀA x = Aᵀb. Twice as fast but squares the
//            condition number; as accurate only where cond(A) is small (B-spline bases with
//            well-spread data: cond(AᵀA) ≈ 1e2..1e4, i.e. ~1e-12 relative error left).
//
// With `leverage` (SPQR only) the solver also returns h_i = a_iᵀ(AᵀA)⁻¹a_i for every row, from
// Rᵀz = Eᵀa_i (‖z‖² = h_i): the quantity MATLAB's polyval uses for its per-point prediction
// standard deviation δ_i = s·sqrt(1 + h_i), s = ‖r‖/sqrt(m − n) (Petrovic-T §7.2.1, App. B).
// Meant for systems with few columns (polynomial sections): its cost is rows × nnz(R).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace trajopt::fit {

enum class SparseMethod { spqr, cholmod };

inline const char* to_string(SparseMethod m) { return m == SparseMethod::spqr ? "spqr" : "cholmod"; }

// A in triplet form (duplicates are summed) and the right-hand side b.
struct SparseSystem {
  int rows = 0, cols = 0;
  std::vector<std::int64_t> row_index, col_index;
  std::vector<double> value;
  std::vector<double> rhs;  // size rows

  SparseSystem() = default;
  SparseSystem(int m, int n) : rows(m), cols(n), rhs(static_cast<std::size_t>(m), 0.0) {}
  void reserve(std::size_t nnz) {
    row_index.reserve(nnz);
    col_index.reserve(nnz);
    value.reserve(nnz);
  }
  void add(int r, int c, double v) {
    row_index.push_back(r);
    col_index.push_back(c);
    value.push_back(v);
  }
};

struct SparseSolveOptions {
  SparseMethod method = SparseMethod::spqr;
  bool leverage = false;  // SPQR only
};

struct SparseSolution {
  std::vector<double> x;         // size cols
  std::vector<double> leverage;  // size rows when asked for
  std::int64_t rank = 0;         // SPQR's rank estimate (cols for CHOLMOD)
  double assemble_s = 0;         // triplet → compressed column (wall)
  double solve_s = 0;            // factorisation + solve (wall)
  double leverage_s = 0;
};

class SparseSolveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws SparseSolveError when the matrix is rank deficient (rank < cols) or a SuiteSparse
// call fails.
SparseSolution solve_least_squares(const SparseSystem& system, const SparseSolveOptions& options = {});

}  // namespace trajopt::fit
