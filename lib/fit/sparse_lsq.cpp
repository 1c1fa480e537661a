#include "fit/sparse_lsq.hpp"

#include <SuiteSparseQR.hpp>
#include <cholmod.h>

#include <chrono>
#include <cmath>
#include <string>

namespace trajopt::fit {
namespace {

using Long = SuiteSparse_long;

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// RAII owner of a cholmod_common and the objects allocated with it.
class Cholmod {
 public:
  Cholmod() {
    cholmod_l_start(&cc_);
    cc_.print = 0;  // failures are reported by exceptions, not on stdout
  }
  ~Cholmod() {
    for (auto* s : sparse_) cholmod_l_free_sparse(&s, &cc_);
    for (auto* d : dense_) cholmod_l_free_dense(&d, &cc_);
    for (auto* f : factor_) cholmod_l_free_factor(&f, &cc_);
    for (auto* t : triplet_) cholmod_l_free_triplet(&t, &cc_);
    if (perm_) cholmod_l_free(static_cast<std::size_t>(perm_n_), sizeof(Long), perm_, &cc_);
    cholmod_l_finish(&cc_);
  }
  Cholmod(const Cholmod&) = delete;
  Cholmod& operator=(const Cholmod&) = delete;
  cholmod_common* cc() { return &cc_; }
  cholmod_sparse* own(cholmod_sparse* s) { return check(s, sparse_); }
  cholmod_dense* own(cholmod_dense* d) { return check(d, dense_); }
  cholmod_factor* own(cholmod_factor* f) { return check(f, factor_); }
  cholmod_triplet* own(cholmod_triplet* t) { return check(t, triplet_); }
  void own_permutation(Long* p, Long n) {
    perm_ = p;
    perm_n_ = n;
  }

 private:
  template <class T>
  T* check(T* p, std::vector<T*>& list) {
    if (!p) throw SparseSolveError("SuiteSparse: allocation or factorisation failed (status " + std::to_string(cc_.status) + ")");
    list.push_back(p);
    return p;
  }
  cholmod_common cc_{};
  std::vector<cholmod_sparse*> sparse_;
  std::vector<cholmod_dense*> dense_;
  std::vector<cholmod_factor*> factor_;
  std::vector<cholmod_triplet*> triplet_;
  Long* perm_ = nullptr;
  Long perm_n_ = 0;
};

cholmod_sparse* to_cholmod(const SparseSystem& s, Cholmod& ch) {
  const std::size_t nnz = s.value.size();
  cholmod_triplet* t = ch.own(cholmod_l_allocate_triplet(static_cast<std::size_t>(s.rows), static_cast<std::size_t>(s.cols),
                                                         nnz, 0, CHOLMOD_REAL, ch.cc()));
  auto* ti = static_cast<Long*>(t->i);
  auto* tj = static_cast<Long*>(t->j);
  auto* tx = static_cast<double*>(t->x);
  for (std::size_t k = 0; k < nnz; ++k) {
    if (s.row_index[k] < 0 || s.row_index[k] >= s.rows || s.col_index[k] < 0 || s.col_index[k] >= s.cols)
      throw SparseSolveError("sparse system: entry outside the matrix");
    ti[k] = s.row_index[k];
    tj[k] = s.col_index[k];
    tx[k] = s.value[k];
  }
  t->nnz = nnz;
  return ch.own(cholmod_l_triplet_to_sparse(t, nnz, ch.cc()));
}

cholmod_dense* dense_vector(const std::vector<double>& v, Cholmod& ch) {
  cholmod_dense* d = ch.own(cholmod_l_allocate_dense(v.size(), 1, v.size(), CHOLMOD_REAL, ch.cc()));
  auto* x = static_cast<double*>(d->x);
  for (std::size_t i = 0; i < v.size(); ++i) x[i] = v[i];
  return d;
}

// Position of R(k,k) in column k of the compressed-column upper-triangular R.
Long diagonal_entry(const Long* p, const Long* i, Long k) {
  for (Long q = p[k]; q < p[k + 1]; ++q)
    if (i[q] == k) return q;
  return -1;
}

void solve_spqr(const SparseSystem& s, const SparseSolveOptions& o, SparseSolution& out) {
  Cholmod ch;
  const double t0 = now_s();
  cholmod_sparse* A = to_cholmod(s, ch);
  cholmod_dense* B = dense_vector(s.rhs, ch);
  const double t1 = now_s();
  cholmod_dense* C = nullptr;
  cholmod_sparse* R = nullptr;
  Long* E = nullptr;
  const Long n = s.cols;
  const Long rank = SuiteSparseQR<double>(SPQR_ORDERING_DEFAULT, SPQR_DEFAULT_TOL, n, A, B, &C, &R, &E, ch.cc());
  if (C) ch.own(C);
  if (R) ch.own(R);
  if (E) ch.own_permutation(E, n);
  if (rank < 0 || !C || !R) throw SparseSolveError("SuiteSparseQR failed (status " + std::to_string(ch.cc()->status) + ")");
  out.rank = rank;
  if (rank < n)
    throw SparseSolveError("least-squares matrix is rank deficient (rank " + std::to_string(rank) + " of " +
                           std::to_string(n) + " columns): too few distinct altitudes for the model");
  // Back substitution R z = C(0:n), then x(E(k)) = z(k).
  const auto* Rp = static_cast<const Long*>(R->p);
  const auto* Ri = static_cast<const Long*>(R->i);
  const auto* Rx = static_cast<const double*>(R->x);
  std::vector<double> z(static_cast<std::size_t>(n));
  const auto* c = static_cast<const double*>(C->x);
  for (Long k = 0; k < n; ++k) z[static_cast<std::size_t>(k)] = c[k];
  std::vector<Long> diag(static_cast<std::size_t>(n));
  for (Long k = 0; k < n; ++k) {
    diag[static_cast<std::size_t>(k)] = diagonal_entry(Rp, Ri, k);
    if (diag[static_cast<std::size_t>(k)] < 0 || Rx[diag[static_cast<std::size_t>(k)]] == 0.0)
      throw SparseSolveError("least-squares matrix is rank deficient (zero pivot)");
  }
  for (Long k = n; k-- > 0;) {
    const double zk = z[static_cast<std::size_t>(k)] / Rx[diag[static_cast<std::size_t>(k)]];
    z[static_cast<std::size_t>(k)] = zk;
    for (Long q = Rp[k]; q < Rp[k + 1]; ++q)
      if (Ri[q] < k) z[static_cast<std::size_t>(Ri[q])] -= Rx[q] * zk;
  }
  out.x.assign(static_cast<std::size_t>(n), 0.0);
  for (Long k = 0; k < n; ++k) out.x[static_cast<std::size_t>(E ? E[k] : k)] = z[static_cast<std::size_t>(k)];
  const double t2 = now_s();
  out.assemble_s = t1 - t0;
  out.solve_s = t2 - t1;
  if (!o.leverage) return;

  // Leverage h_i = ‖R⁻ᵀ Eᵀ a_i‖²: rows of A grouped from the triplets, forward substitution.
  std::vector<Long> inv(static_cast<std::size_t>(n));
  for (Long k = 0; k < n; ++k) inv[static_cast<std::size_t>(E ? E[k] : k)] = k;
  std::vector<std::size_t> start(static_cast<std::size_t>(s.rows) + 1, 0), order(s.value.size());
  for (auto r : s.row_index) ++start[static_cast<std::size_t>(r) + 1];
  for (std::size_t r = 0; r < static_cast<std::size_t>(s.rows); ++r) start[r + 1] += start[r];
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t q = 0; q < s.value.size(); ++q) order[fill[static_cast<std::size_t>(s.row_index[q])]++] = q;
  }
  out.leverage.assign(static_cast<std::size_t>(s.rows), 0.0);
  std::vector<double> p(static_cast<std::size_t>(n));
  for (std::size_t r = 0; r < static_cast<std::size_t>(s.rows); ++r) {
    Long first = n;
    for (std::size_t q = start[r]; q < start[r + 1]; ++q) {
      const Long k = inv[static_cast<std::size_t>(s.col_index[order[q]])];
      p[static_cast<std::size_t>(k)] += s.value[order[q]];
      first = std::min(first, k);
    }
    double h = 0;
    for (Long k = first; k < n; ++k) {
      double acc = p[static_cast<std::size_t>(k)];
      for (Long q = Rp[k]; q < Rp[k + 1]; ++q)
        if (Ri[q] < k && Ri[q] >= first) acc -= Rx[q] * p[static_cast<std::size_t>(Ri[q])];
      const double zk = acc / Rx[diag[static_cast<std::size_t>(k)]];
      p[static_cast<std::size_t>(k)] = zk;  // p(0:k−1) now holds z(0:k−1)
      h += zk * zk;
    }
    out.leverage[r] = h;
    for (Long k = first; k < n; ++k) p[static_cast<std::size_t>(k)] = 0.0;
  }
  out.leverage_s = now_s() - t2;
}

void solve_cholmod(const SparseSystem& s, SparseSolution& out) {
  Cholmod ch;
  const double t0 = now_s();
  cholmod_sparse* A = to_cholmod(s, ch);
  cholmod_dense* b = dense_vector(s.rhs, ch);
  const double t1 = now_s();
  cholmod_sparse* At = ch.own(cholmod_l_transpose(A, 1, ch.cc()));
  cholmod_sparse* N = ch.own(cholmod_l_aat(At, nullptr, 0, 1, ch.cc()));  // AᵀA, both triangles
  cholmod_sparse* Nu = ch.own(cholmod_l_copy(N, 1, 1, ch.cc()));          // symmetric, upper stored
  cholmod_dense* y = ch.own(cholmod_l_zeros(static_cast<std::size_t>(s.cols), 1, CHOLMOD_REAL, ch.cc()));
  double one[2] = {1, 0}, zero[2] = {0, 0};
  cholmod_l_sdmult(A, 1, one, zero, b, y, ch.cc());  // y = Aᵀb
  cholmod_factor* L = ch.own(cholmod_l_analyze(Nu, ch.cc()));
  cholmod_l_factorize(Nu, L, ch.cc());
  if (ch.cc()->status == CHOLMOD_NOT_POSDEF || L->minor < L->n)
    throw SparseSolveError("normal equations are not positive definite: the model is not determined by the data");
  cholmod_dense* x = ch.own(cholmod_l_solve(CHOLMOD_A, L, y, ch.cc()));
  const auto* xv = static_cast<const double*>(x->x);
  out.x.assign(xv, xv + s.cols);
  out.rank = s.cols;
  out.assemble_s = t1 - t0;
  out.solve_s = now_s() - t1;
}

}  // namespace

SparseSolution solve_least_squares(const SparseSystem& system, const SparseSolveOptions& options) {
  if (system.rows < system.cols || system.cols <= 0)
    throw SparseSolveError("least-squares system has fewer rows (" + std::to_string(system.rows) + ") than unknowns (" +
                           std::to_string(system.cols) + ")");
  if (system.rhs.size() != static_cast<std::size_t>(system.rows))
    throw SparseSolveError("sparse system: right-hand side size differs from the row count");
  SparseSolution out;
  if (options.method == SparseMethod::spqr) {
    solve_spqr(system, options, out);
  } else {
    if (options.leverage) throw SparseSolveError("leverage needs the SPQR solver");
    solve_cholmod(system, out);
  }
  for (double v : out.x)
    if (!std::isfinite(v)) throw SparseSolveError("least-squares solution is not finite");
  return out;
}

}  // namespace trajopt::fit
