// SparseCholesky: see sparse_cholesky.h for why factorize() and solve() share one lock.
#include "fit/sparse_cholesky.h"

#include <mutex>

namespace pnsimp {
namespace {

// The one piece of process-wide state: it stands for the BLAS's own (its unlocked buffer pool).
std::mutex& blas_mutex() {
    static std::mutex m;
    return m;
}

}  // namespace

SparseCholesky::SparseCholesky() {
    llt_.cholmod().print = 0;  // a failure (not positive definite) is reported by info(), not printed
}

bool SparseCholesky::factorize(const Matrix& H, const std::function<void()>& between) {
    if (H.nonZeros() != analyzed_nonzeros_) {
        llt_.analyzePattern(H);
        analyzed_nonzeros_ = H.nonZeros();
    }
    if (between) between();
    std::lock_guard<std::mutex> lock(blas_mutex());
    llt_.factorize(H);
    return llt_.info() == Eigen::Success;
}

bool SparseCholesky::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
    std::lock_guard<std::mutex> lock(blas_mutex());
    x = llt_.solve(b);
    return llt_.info() == Eigen::Success && x.allFinite();
}

}  // namespace pnsimp
