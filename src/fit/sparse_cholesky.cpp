// SparseCholesky: see sparse_cholesky.h for why factorize() and solve() share one lock and why
// a factorization with a `between` callback runs on a helper thread.
#include "fit/sparse_cholesky.h"

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <future>
#include <mutex>
#include <system_error>
#include <thread>

namespace pnsimp {

struct SparseCholesky::State {
    // Supernodal: dense BLAS on the supernodes. On a 40k-face base (99,855 unknowns) one
    // factorization took 4.7 s with Eigen's SimplicialLDLT and 0.6 s here (serial OpenBLAS).
    Eigen::CholmodSupernodalLLT<Matrix, Eigen::Upper> llt;
    Matrix H;  // CHOLMOD reads the matrix in place while it factorizes
    Eigen::Index analyzed_nonzeros = -1;

    State() { llt.cholmod().print = 0; }  // not positive definite is reported by info(), not printed

    bool factorize() {
        llt.factorize(H);
        return llt.info() == Eigen::Success;
    }
};

namespace {

// The process-wide state, both standing for the BLAS's own: its unlocked buffer pool, and the
// helpers that may still be inside it.
std::mutex& blas_mutex() {
    static std::mutex m;
    return m;
}

struct Helpers {
    std::mutex m;
    std::condition_variable idle;
    int running = 0;
};

Helpers& helpers() {
    // Never destroyed: the atexit hook below and a finishing helper may use it during exit.
    static Helpers* h = [] {
        auto* p = new Helpers;
        std::atexit([] {
            Helpers& s = helpers();
            std::unique_lock<std::mutex> lock(s.m);
            s.idle.wait(lock, [&] { return s.running == 0; });
        });
        return p;
    }();
    return *h;
}

}  // namespace

SparseCholesky::SparseCholesky() : state_(std::make_shared<State>()) {}

bool SparseCholesky::factorize(Matrix H, const std::function<void()>& between) {
    State& s = *state_;
    s.H = std::move(H);
    if (s.H.nonZeros() != s.analyzed_nonzeros) {
        s.llt.analyzePattern(s.H);
        s.analyzed_nonzeros = s.H.nonZeros();
    }
    if (!between) {
        std::lock_guard<std::mutex> lock(blas_mutex());
        return s.factorize();
    }
    between();
    std::promise<bool> promise;
    std::future<bool> done = promise.get_future();
    Helpers& h = helpers();
    {
        std::lock_guard<std::mutex> lock(h.m);
        ++h.running;
    }
    try {
        std::thread([state = state_, promise = std::move(promise), &h]() mutable {
            try {
                std::lock_guard<std::mutex> lock(blas_mutex());
                promise.set_value(state->factorize());
            } catch (...) {
                promise.set_exception(std::current_exception());
            }
            state.reset();  // an abandoned factorization's memory goes now, before exit may come
            std::lock_guard<std::mutex> lock(h.m);
            if (--h.running == 0) h.idle.notify_all();
        }).detach();
    } catch (const std::system_error&) {  // no thread to be had: factorize here, uncancellable
        {
            std::lock_guard<std::mutex> lock(h.m);
            --h.running;
        }
        std::lock_guard<std::mutex> lock(blas_mutex());
        return s.factorize();
    }
    try {
        while (done.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) between();
    } catch (...) {
        state_ = std::make_shared<State>();  // the helper keeps the old state until it finishes
        throw;
    }
    return done.get();
}

bool SparseCholesky::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
    std::lock_guard<std::mutex> lock(blas_mutex());
    x = state_->llt.solve(b);
    return state_->llt.info() == Eigen::Success && x.allFinite();
}

}  // namespace pnsimp
