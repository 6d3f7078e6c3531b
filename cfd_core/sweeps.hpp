// sweeps.hpp: the implicit operator's approximate solve by block-hybrid symmetric Gauss-Seidel:
// Gauss-Seidel in node order within fixed blocks of consecutive nodes (forward, then backward), Jacobi
// between blocks. The blocks relax in parallel, each reading the others' values of the last
// half-sweep, so there are no races and no colouring; their number does not depend on the thread
// count (RCM order keeps most edges inside a block), so neither do the results.
#pragma once

#include <algorithm>
#include <vector>

#include <Eigen/Dense>

namespace cfd {

struct SweepBlocks {
    std::vector<long> start;  // block b holds nodes [start[b], start[b + 1])
    SweepBlocks() = default;
    SweepBlocks(long n_nodes, int count) {
        const long blocks = std::min((long)count, std::max(n_nodes, 1L));
        start.resize(blocks + 1);
        for (long b = 0; b <= blocks; b++) start[b] = b * n_nodes / blocks;
    }
    long count() const { return (long)start.size() - 1; }
};

// The stored blocks stream in the sweep's direction; asked for 2 KB (about three nodes' blocks) ahead,
// they arrive in time: without it each node's first block stalls on memory (docs/decisions.md, "The
// preconditioner's cost").
constexpr long kPrefetchDistance = 1024;

// dq ~ (D + O)^-1 (sign rhs) from dq = 0 by `sweeps` symmetric sweeps, V unknowns per node. The
// operator's form gives, per node i, its inverted diagonal block and subtracts its neighbours'
// products O_ij dq_j from the right-hand side, dq_j this half-sweep's value inside node i's block
// [lo, hi) and the last half-sweep's outside it:
//   const Eigen::Matrix<double, V, V, Eigen::RowMajor>& form.inverse_diagonal(i)
//   void form.subtract_neighbours(i, lo, hi, ahead, dq, dq_previous, Eigen::Matrix<double, V, 1>& rhs)
// (ahead: the prefetch distance in the sweep's direction, for a form that streams stored blocks).
// one node's update: dq_i = D_i^-1 (sign rhs_i - sum_j O_ij dq_j)
template <int V, class Form>
void relax(const Form& form, long i, long lo, long hi, long ahead, const double* rhs_vector, double sign, double* dq,
           const double* dq_previous) {
    Eigen::Matrix<double, V, 1> rhs;
    for (int v = 0; v < V; v++) rhs(v) = sign * rhs_vector[V * i + v];
    form.subtract_neighbours(i, lo, hi, ahead, dq, dq_previous, rhs);
    Eigen::Map<Eigen::Matrix<double, V, 1>> update(&dq[V * i]);
    update = form.inverse_diagonal(i) * rhs;
}

template <int V, class Form>
void symmetric_sweeps(const Form& form, const SweepBlocks& blocks, int sweeps, long n_nodes, const double* rhs_vector,
                      double sign, double* dq, double* dq_previous) {
    const long n = V * n_nodes;
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; i++) dq[i] = dq_previous[i] = 0.0;
    const long count = blocks.count();
    for (int sweep = 0; sweep < sweeps; sweep++)
        for (int direction = 0; direction < 2; direction++) {
#pragma omp parallel for schedule(static)
            for (long b = 0; b < count; b++) {
                const long lo = blocks.start[b], hi = blocks.start[b + 1];
                if (direction == 0)
                    for (long i = lo; i < hi; i++) relax<V>(form, i, lo, hi, kPrefetchDistance, rhs_vector, sign, dq, dq_previous);
                else
                    for (long i = hi - 1; i >= lo; i--) relax<V>(form, i, lo, hi, -kPrefetchDistance, rhs_vector, sign, dq, dq_previous);
            }
#pragma omp parallel for schedule(static)
            for (long i = 0; i < n; i++) dq_previous[i] = dq[i];
        }
}

}  // namespace cfd
