// The fit's sparse Cholesky factorization: CHOLMOD's supernodal LLᵀ (Chen, Davis, Hager,
// Rajamanickam, ACM TOMS 35(3), 2008) through Eigen's CholmodSupport, with its BLAS calls
// serialized across the process.
//
// Why the lock: the supernodes are dense BLAS/LAPACK calls, and the BLAS install-deps.sh installs
// (Debian's libopenblas0-serial, chosen so that the result does not depend on a BLAS thread count)
// is built without OpenBLAS's USE_LOCKING: its buffer pool is not safe for two callers at once.
// Two fits factorizing in two threads got wrong solutions (a 10,648-unknown system, solution off
// by a norm of up to 60, in 20 of 20 rounds). factorize() and solve() therefore hold one
// process-wide mutex; the symbolic analysis (ordering) calls no BLAS and runs unlocked.
// Other code of the same process that calls that BLAS from another thread at the same time is
// not covered by this lock.
//
// Why a helper thread: one numeric factorization of the largest fit (a 60,000-face base, 150,000
// unknowns, 1.2·10¹⁰ flops) runs for 1.0–1.4 s in CHOLMOD, which has no cancel point inside.
// With a `between` callback, the factorization runs on a thread of its own while the caller runs
// `between` every 50 ms; if `between` throws (a cancel), the caller leaves at once and the helper
// finishes on its own, on data it shares ownership of, and frees it. Process exit waits for such
// a helper (an atexit hook), so that it never runs while the BLAS library is being torn down.
#pragma once

#include <Eigen/CholmodSupport>
#include <Eigen/Sparse>
#include <functional>
#include <memory>

namespace pnsimp {

class SparseCholesky {
public:
    using Matrix = Eigen::SparseMatrix<double>;

    SparseCholesky();
    SparseCholesky(const SparseCholesky&) = delete;
    SparseCholesky& operator=(const SparseCholesky&) = delete;

    // Factorizes the symmetric H from its upper triangle. The ordering and symbolic factorization
    // are computed again only when H's number of non-zeros changes (the fit's pattern is fixed).
    // False if H is not positive definite. `between`, if given, runs after the analysis and then
    // every 50 ms on the calling thread while the factorization runs on a helper thread; what it
    // throws leaves factorize() at once (see above), and the object is then as if new.
    bool factorize(Matrix H, const std::function<void()>& between = {});
    // x = H⁻¹ b with the last factorization; false on failure or when x is not finite.
    bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x);

private:
    // What a factorization reads and writes, owned jointly by this object and a helper thread.
    struct State;
    std::shared_ptr<State> state_;
};

}  // namespace pnsimp
