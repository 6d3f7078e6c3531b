// krylov.hpp: flexible GMRES (Saad, SIAM J. Sci. Comput. 14, 1993), right-preconditioned, one cycle.
//
//   solve A x = b from x = 0: Arnoldi on A M^-1 with the preconditioned directions z_j = M^-1 v_j
//   kept, so M may change from one iteration to the next; x = sum_j z_j y_j with y the least-squares
//   solution of the small Hessenberg problem, whose residual is the true residual ||b - A x||
//   (right preconditioning: the stopping test sees the residual itself, not a preconditioned one).
//
// The vectors are plain arrays; the operator, the preconditioner and the inner product come from
// the caller, so the solver neither owns the residual nor knows the mesh. Eigen's GMRES is left
// preconditioned and its Hessenberg is sized by the problem, which is why this one exists.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

namespace cfd {

struct KrylovReport {
    int iterations = 0;
    bool failed = false;            // a product or an inner product was not finite (x from the iterations before)
    double initial_residual = 0.0;  // ||b||
    double final_residual = 0.0;    // ||b - A x|| (from the least-squares problem: exact in exact arithmetic)
};

// Storage reused from call to call (the basis is the memory: 2 m + 1 vectors of the problem's size).
struct KrylovWorkspace {
    std::vector<std::vector<double>> basis, directions;
    void reserve(int m, long size) {
        basis.resize(m + 1);
        directions.resize(m);
        for (auto& v : basis) v.resize(size);
        for (auto& z : directions) z.resize(size);
    }
};

// apply(in, out): out = A in; precondition(in, out): out ~ M^-1 in; dot(a, b): the inner product
// (its norm is the residual's); the loop stops when ||b - A x|| <= tolerance ||b|| or after
// max_iterations. Elementwise loops run in parallel: they do not depend on the thread count.
template <class Apply, class Precondition, class Dot>
KrylovReport fgmres(long size, const double* b, double* x, int max_iterations, double tolerance, Apply&& apply,
                    Precondition&& precondition, Dot&& dot, KrylovWorkspace& work) {
    KrylovReport report;
    std::fill(x, x + size, 0.0);
    const double beta = std::sqrt(dot(b, b));
    report.initial_residual = report.final_residual = beta;
    if (!(beta > 0.0) || !std::isfinite(beta)) return report;
    work.reserve(max_iterations, size);
    auto& v = work.basis;
    auto& z = work.directions;
#pragma omp parallel for schedule(static)
    for (long i = 0; i < size; i++) v[0][i] = b[i] / beta;
    Eigen::MatrixXd hessenberg = Eigen::MatrixXd::Zero(max_iterations + 1, max_iterations);
    Eigen::VectorXd y;
    int k = 0;
    while (k < max_iterations) {
        precondition(v[k].data(), z[k].data());
        apply(z[k].data(), v[k + 1].data());
        for (int j = 0; j <= k; j++) {  // modified Gram-Schmidt
            const double h = dot(v[k + 1].data(), v[j].data());
            hessenberg(j, k) = h;
            double* w = v[k + 1].data();
            const double* vj = v[j].data();
#pragma omp parallel for schedule(static)
            for (long i = 0; i < size; i++) w[i] -= h * vj[i];
        }
        const double h = std::sqrt(dot(v[k + 1].data(), v[k + 1].data()));
        hessenberg(k + 1, k) = h;
        if (!std::isfinite(h) || !hessenberg.col(k).allFinite()) {  // keep the k directions that were good
            report.failed = true;
            break;
        }
        k++;
        // min ||beta e1 - H y|| on the (k + 1) x k Hessenberg: a small dense least-squares problem
        Eigen::VectorXd rhs = Eigen::VectorXd::Zero(k + 1);
        rhs(0) = beta;
        const auto H = hessenberg.topLeftCorner(k + 1, k);
        y = H.colPivHouseholderQr().solve(rhs);
        report.final_residual = (rhs - H * y).norm();
        report.iterations = k;
        if (report.final_residual <= tolerance * beta || !(h > 0.0)) break;
        double* w = v[k].data();
#pragma omp parallel for schedule(static)
        for (long i = 0; i < size; i++) w[i] /= h;
    }
    for (int j = 0; j < k; j++) {
        const double* zj = z[j].data();
        const double yj = y(j);
#pragma omp parallel for schedule(static)
        for (long i = 0; i < size; i++) x[i] += yj * zj[i];
    }
    return report;
}

// The inner product summed over fixed chunks in parallel and the chunks in order: the same bits on
// any number of threads.
inline double chunked_dot(long size, const double* a, const double* b) {
    constexpr long chunks = 64;
    double partial[chunks];
#pragma omp parallel for schedule(static)
    for (long c = 0; c < chunks; c++) {
        double sum = 0.0;
        for (long i = c * size / chunks; i < (c + 1) * size / chunks; i++) sum += a[i] * b[i];
        partial[c] = sum;
    }
    double total = 0.0;
    for (long c = 0; c < chunks; c++) total += partial[c];
    return total;
}

}  // namespace cfd
