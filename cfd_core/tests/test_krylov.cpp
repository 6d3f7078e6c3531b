// krylov.hpp: FGMRES solves a nonsymmetric system to its tolerance and reports the true residual,
// converges in fewer iterations with a good preconditioner and with one that changes every
// iteration; the chunked inner product gives the same bits on any number of threads.
#include "check.hpp"
#include "krylov.hpp"

using namespace cfd;
using namespace cfd::test;

int main() {
    const long n = 60;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    for (long i = 0; i < n; i++) {
        A(i, i) = 3.0 + std::sin(i);
        if (i > 0) A(i, i - 1) = -1.2;
        if (i + 1 < n) A(i, i + 1) = -0.6;
        A(i, (i * 7) % n) += 0.3;
    }
    Eigen::VectorXd b(n);
    for (long i = 0; i < n; i++) b(i) = std::cos(0.2 * i);
    auto apply = [&](const double* in, double* out) { Eigen::Map<Eigen::VectorXd>(out, n) = A * Eigen::Map<const Eigen::VectorXd>(in, n); };
    auto dot = [&](const double* a, const double* c) { return chunked_dot(n, a, c); };
    KrylovWorkspace work;
    Eigen::VectorXd x(n);
    auto identity = [&](const double* in, double* out) { std::copy(in, in + n, out); };
    const KrylovReport plain = fgmres(n, b.data(), x.data(), 60, 1e-10, apply, identity, dot, work);
    const double true_residual = (b - A * x).norm();
    check(!plain.failed && plain.final_residual <= 1e-10 * b.norm(), "no preconditioner: converged to 1e-10", plain.final_residual / b.norm(), 1e-10);
    check_below("the reported residual is the true one", std::fabs(true_residual - plain.final_residual) / b.norm(), 1e-13);
    auto jacobi = [&](const double* in, double* out) { for (long i = 0; i < n; i++) out[i] = in[i] / A(i, i); };
    const KrylovReport preconditioned = fgmres(n, b.data(), x.data(), 60, 1e-10, apply, jacobi, dot, work);
    check(preconditioned.iterations < plain.iterations && (b - A * x).norm() <= 1e-9 * b.norm(),
          "Jacobi-preconditioned: converged in fewer iterations", preconditioned.iterations);
    int calls = 0;  // a preconditioner that changes from call to call (what makes GMRES flexible)
    auto varying = [&](const double* in, double* out) {
        const double s = 1.0 + 0.3 * std::sin(calls++);
        for (long i = 0; i < n; i++) out[i] = s * in[i] / A(i, i);
    };
    const KrylovReport flexible = fgmres(n, b.data(), x.data(), 60, 1e-10, apply, varying, dot, work);
    check(!flexible.failed && (b - A * x).norm() <= 1e-9 * b.norm(), "a varying preconditioner: converged", (b - A * x).norm() / b.norm());
    const KrylovReport capped = fgmres(n, b.data(), x.data(), 3, 1e-12, apply, identity, dot, work);
    check(capped.iterations == 3 && capped.final_residual < capped.initial_residual, "stopped at the cap, the residual reduced");
    std::vector<double> big(100003);
    for (size_t i = 0; i < big.size(); i++) big[i] = std::sin(0.001 * i) * 1e3 + 1.0 / (i + 1.0);
    set_threads(1);
    const double one = chunked_dot((long)big.size(), big.data(), big.data());
    set_threads(2);
    const double two = chunked_dot((long)big.size(), big.data(), big.data());
    double plain_sum = 0.0;
    for (double v : big) plain_sum += v * v;
    check(one == two, "chunked_dot: the same bits on 1 and 2 threads");
    check_below("chunked_dot = the plain sum to round-off", std::fabs(one - plain_sum) / plain_sum, 1e-13);
    return summary();
}
