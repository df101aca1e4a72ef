// The fit's sparse Cholesky factorization (fit/sparse_cholesky.h): solutions of shifted grid
// Laplacians against a known x, refusal of an indefinite matrix, a changed pattern, a
// factorization on the helper thread (with a `between` callback) equal to one without, a cancel
// leaving the object usable, and two threads factorizing at once getting the serial bits
// (Debian's serial OpenBLAS is not safe for concurrent callers; without SparseCholesky's lock
// this test got wrong solutions).
#include <gtest/gtest.h>

#include <cstdio>
#include <thread>
#include <vector>

#include "fit/sparse_cholesky.h"

namespace pnsimp {
namespace {

using Matrix = SparseCholesky::Matrix;

// L + shift·I on a g×g×g grid (6-neighbour Laplacian) or, when `flat`, on g separate g×g planes
// (4 neighbours): the same size, another pattern.
Matrix grid_system(int g, double shift, bool flat = false) {
    const int n = g * g * g;
    std::vector<Eigen::Triplet<double>> t;
    auto id = [g](int i, int j, int k) { return (i * g + j) * g + k; };
    auto link = [&t](int a, int b) {
        t.emplace_back(a, b, -1.0);
        t.emplace_back(b, a, -1.0);
    };
    for (int i = 0; i < g; ++i)
        for (int j = 0; j < g; ++j)
            for (int k = 0; k < g; ++k) {
                const int a = id(i, j, k);
                t.emplace_back(a, a, (flat ? 4.0 : 6.0) + shift);
                if (flat) {
                    if (k + 1 < g) link(a, id(i, j, k + 1));
                    if (j + 1 < g) link(a, id(i, j + 1, k));
                    continue;
                }
                if (i + 1 < g) link(a, id(i + 1, j, k));
                if (j + 1 < g) link(a, id(i, j + 1, k));
                if (k + 1 < g) link(a, id(i, j, k + 1));
            }
    Matrix A(n, n);
    A.setFromTriplets(t.begin(), t.end());
    return A;
}

Eigen::VectorXd known_x(Eigen::Index n) {
    Eigen::VectorXd x(n);
    for (Eigen::Index i = 0; i < n; ++i) x[i] = std::sin(0.37 * double(i)) + 0.25;
    return x;
}

TEST(SparseCholesky, SolvesShiftedLaplaciansAndRefusesAnIndefiniteOne) {
    SparseCholesky llt;
    for (const bool flat : {false, true, false}) {  // the pattern changes twice: analyzed again
        const Matrix A = grid_system(12, 0.05, flat);
        const Eigen::VectorXd x_true = known_x(A.rows());
        Eigen::VectorXd x;
        ASSERT_TRUE(llt.factorize(A)) << flat;
        ASSERT_TRUE(llt.solve(A * x_true, x)) << flat;
        // Condition number below (12 + 0.05) / 0.05 ≈ 240: about 1e-13 relative error.
        EXPECT_LT((x - x_true).norm() / x_true.norm(), 1e-11) << flat;
    }
    // The Laplacian's smallest eigenvalue is 6 − 6cos(π/13) ≈ 0.17 and its largest below 12:
    // shifted by −1 it has eigenvalues of both signs.
    EXPECT_FALSE(llt.factorize(grid_system(12, -1.0)));
    // A failed factorization is followed by a good one on the same pattern.
    const Matrix A = grid_system(12, 0.05);
    Eigen::VectorXd x;
    ASSERT_TRUE(llt.factorize(A));
    ASSERT_TRUE(llt.solve(A * known_x(A.rows()), x));
    EXPECT_LT((x - known_x(A.rows())).norm() / known_x(A.rows()).norm(), 1e-11);
}

struct Cancelled {};

TEST(SparseCholesky, AFactorizationWithACallbackEqualsOneWithoutAndACancelLeavesItUsable) {
    const Matrix A = grid_system(16, 0.01), B = grid_system(16, 0.5);
    const Eigen::VectorXd b = known_x(A.rows());
    Eigen::VectorXd inline_x, helper_x;
    SparseCholesky plain, helped;
    ASSERT_TRUE(plain.factorize(A));
    ASSERT_TRUE(plain.solve(b, inline_x));
    int calls = 0;
    ASSERT_TRUE(helped.factorize(A, [&] { ++calls; }));
    ASSERT_TRUE(helped.solve(b, helper_x));
    EXPECT_GE(calls, 1);  // at least once, after the analysis
    EXPECT_TRUE(helper_x == inline_x) << "the helper thread computes the same bits";

    // A throw at the first call (before the helper starts) and at the second (while it runs, if
    // it is still running 50 ms in: C, 32,768 unknowns, takes about 0.1 s) both leave
    // factorize(); the object then works as if new while the abandoned helper finishes.
    const Matrix C = grid_system(32, 0.01);
    for (const int throw_at : {1, 2}) {
        SparseCholesky llt;
        int k = 0;
        bool thrown = false;
        try {
            EXPECT_TRUE(llt.factorize(C, [&] {
                if (++k == throw_at) throw Cancelled{};
            }));
        } catch (const Cancelled&) {
            thrown = true;
        }
        EXPECT_TRUE(thrown || throw_at == 2) << "the first call always comes";
        if (throw_at == 2) std::printf("[ info ] cancel at the second call: %s\n", thrown ? "thrown" : "finished first");
        Eigen::VectorXd x;
        ASSERT_TRUE(llt.factorize(B, [] {}));
        ASSERT_TRUE(llt.solve(B * b, x));
        EXPECT_LT((x - b).norm() / b.norm(), 1e-11) << throw_at;
    }
}

TEST(SparseCholesky, ConcurrentFactorizationsEqualSerialOnes) {
    // Big enough for supernodes of dense BLAS work (4,096 unknowns, fill of a 3D grid).
    const Matrix A = grid_system(16, 0.01), B = grid_system(16, 0.5);
    auto run = [](const Matrix& M) {
        SparseCholesky llt;
        Eigen::VectorXd x;
        EXPECT_TRUE(llt.factorize(M));
        EXPECT_TRUE(llt.solve(known_x(M.rows()), x));
        return x;
    };
    const Eigen::VectorXd xa = run(A), xb = run(B);
    int differing = 0;
    for (int round = 0; round < 8; ++round) {
        std::vector<Eigen::VectorXd> pa(3), pb(3);
        std::thread ta([&] {
            for (auto& x : pa) x = run(A);
        });
        std::thread tb([&] {
            for (auto& x : pb) x = run(B);
        });
        ta.join();
        tb.join();
        for (int k = 0; k < 3; ++k) {
            // Bit for bit: the same matrix, the same calls, only the timing differs.
            differing += pa[k] != xa;
            differing += pb[k] != xb;
        }
    }
    EXPECT_EQ(differing, 0) << "of 48 concurrent solves";
}

}  // namespace
}  // namespace pnsimp
