// sweeps.hpp: block symmetric Gauss-Seidel on an operator of the test's own (a chain of 2 x 2
// blocks): many sweeps solve the system, in one block or several; one sweep is one forward and one
// backward Gauss-Seidel pass; the results are the same bits on any number of threads.
#include "check.hpp"
#include "sweeps.hpp"

using namespace cfd;
using namespace cfd::test;

constexpr int V = 2;
using Mat = Eigen::Matrix<double, V, V, Eigen::RowMajor>;

// A = block tridiagonal: D_i on the diagonal, -I to the previous and next nodes
struct Chain {
    long n;
    std::vector<Mat> inverse;
    explicit Chain(long nodes) : n(nodes), inverse(nodes) {
        for (long i = 0; i < n; i++) {
            Mat d;
            d << 4.0 + 0.1 * (i % 3), 1.0, -0.5, 3.5;
            inverse[i] = d.inverse();
        }
    }
    const Mat& inverse_diagonal(long i) const { return inverse[i]; }
    void subtract_neighbours(long i, long lo, long hi, long, const double* dq, const double* dq_previous,
                             Eigen::Matrix<double, V, 1>& rhs) const {
        for (long j : {i - 1, i + 1}) {
            if (j < 0 || j >= n) continue;
            const double* source = (j >= lo && j < hi) ? &dq[V * j] : &dq_previous[V * j];
            for (int v = 0; v < V; v++) rhs(v) += source[v];  // minus (-I) dq_j
        }
    }
    Eigen::VectorXd times(const Eigen::VectorXd& x) const {  // A x
        Eigen::VectorXd y(V * n);
        for (long i = 0; i < n; i++) {
            const Eigen::Matrix<double, V, 1> xi = x.segment<V>(V * i);
            Eigen::Matrix<double, V, 1> yi = inverse[i].inverse() * xi;
            if (i > 0) yi -= x.segment<V>(V * (i - 1));
            if (i + 1 < n) yi -= x.segment<V>(V * (i + 1));
            y.segment<V>(V * i) = yi;
        }
        return y;
    }
};

int main() {
    const long n = 40;
    const Chain chain(n);
    Eigen::VectorXd b(V * n);
    for (long k = 0; k < V * n; k++) b(k) = std::sin(0.3 * k) + 0.1;
    std::vector<double> dq(V * n), dq_previous(V * n);
    for (int blocks : {1, 4}) {
        symmetric_sweeps<V>(chain, SweepBlocks(n, blocks), 60, n, b.data(), 1.0, dq.data(), dq_previous.data());
        const Eigen::VectorXd x = Eigen::Map<Eigen::VectorXd>(dq.data(), V * n);
        check_below("60 sweeps in " + std::to_string(blocks) + " block(s) solve A x = b", (chain.times(x) - b).norm() / b.norm(), 1e-12);
    }
    {  // one sweep: x = backward(forward(0)), by hand
        Eigen::VectorXd x = Eigen::VectorXd::Zero(V * n);
        for (int direction = 0; direction < 2; direction++)
            for (long step = 0; step < n; step++) {
                const long i = direction == 0 ? step : n - 1 - step;
                Eigen::Matrix<double, V, 1> r = -b.segment<V>(V * i);  // sign -1
                if (i > 0) r += x.segment<V>(V * (i - 1));
                if (i + 1 < n) r += x.segment<V>(V * (i + 1));
                x.segment<V>(V * i) = chain.inverse[i] * r;
            }
        symmetric_sweeps<V>(chain, SweepBlocks(n, 1), 1, n, b.data(), -1.0, dq.data(), dq_previous.data());
        check_below("one sweep = a forward and a backward pass of (A x = -b)",
                    (Eigen::Map<Eigen::VectorXd>(dq.data(), V * n) - x).cwiseAbs().maxCoeff(), 1e-15);
    }
    {  // the blocks do not depend on the thread count, so neither do the bits
        std::vector<double> one(V * n), three(V * n), previous(V * n);
        set_threads(1);
        symmetric_sweeps<V>(chain, SweepBlocks(n, 5), 3, n, b.data(), 1.0, one.data(), previous.data());
        set_threads(3);
        symmetric_sweeps<V>(chain, SweepBlocks(n, 5), 3, n, b.data(), 1.0, three.data(), previous.data());
        check(one == three, "1 and 3 threads: the same bits");
    }
    check(SweepBlocks(3, 8).count() == 3 && SweepBlocks(100, 8).start[4] == 50, "blocks: at most one per node, equal shares");
    return summary();
}
