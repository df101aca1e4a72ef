// The fit's sparse Cholesky factorization: CHOLMOD's supernodal LLᵀ (Chen, Davis, Hager,
// Rajamanickam, ACM TOMS 35(3), 2008) through Eigen's CholmodSupport, with its BLAS calls
// serialized across the process.
//
// Why the lock: the supernodes are dense BLAS/LAPACK calls, and the BLAS install-deps.sh installs
// (Debian's libopenblas0-serial, chosen so that the result does not depend on a BLAS thread count)
// is built without OpenBLAS's USE_LOCKING: its buffer pool is not safe for two callers at once.
// Two fits factorizing in two threads got wrong solutions (2026-12-18: a 10,648-unknown system,
// solution off by a norm of up to 60, in 20 of 20 rounds). factorize() and solve() therefore hold
// one process-wide mutex; the symbolic analysis (ordering) calls no BLAS and runs unlocked.
// Other code of the same process that calls that BLAS from another thread at the same time is
// not covered by this lock.
#pragma once

#include <Eigen/CholmodSupport>
#include <Eigen/Sparse>
#include <functional>

namespace pnsimp {

class SparseCholesky {
public:
    using Matrix = Eigen::SparseMatrix<double>;

    SparseCholesky();
    SparseCholesky(const SparseCholesky&) = delete;
    SparseCholesky& operator=(const SparseCholesky&) = delete;

    // Factorizes the symmetric H from its upper triangle. The ordering and symbolic factorization
    // are computed again only when H's number of non-zeros changes (the fit's pattern is fixed).
    // False if H is not positive definite. `between` runs after the analysis (a cancel point:
    // the analysis and the factorization take up to a second each on a large fit).
    bool factorize(const Matrix& H, const std::function<void()>& between = {});
    // x = H⁻¹ b with the last factorization; false on failure or when x is not finite.
    bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x);

private:
    // Supernodal: dense BLAS on the supernodes. On a 40k-face base (99,855 unknowns) one
    // factorization took 4.7 s with Eigen's SimplicialLDLT and 0.6 s here (serial OpenBLAS).
    Eigen::CholmodSupernodalLLT<Matrix, Eigen::Upper> llt_;
    Eigen::Index analyzed_nonzeros_ = -1;
};

}  // namespace pnsimp
