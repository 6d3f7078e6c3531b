// edge_graph.hpp: the edges around each node, in the one fixed order every per-node gather uses
// (so that sums do not depend on the thread count), and the mesh's geometry as the edge-based parts
// read it.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "dual_mesh.hpp"
#include "gas.hpp"

namespace cfd {

struct EdgeGraph {
    // per node i, entries [start[i], start[i + 1]): the edge, the other node, +1 if i is the edge's
    // first node (-1 if its second); 32-bit, as the sweeps stream them
    std::vector<long> start;
    std::vector<int32_t> edge, other;
    std::vector<int8_t> sign;

    EdgeGraph() = default;
    explicit EdgeGraph(const DualMesh& mesh) {
        const long n = mesh.n_nodes, ne = mesh.n_edges();
        std::vector<long> count(n + 1, 0);
        for (long e = 0; e < ne; e++) {
            count[mesh.edges[2 * e] + 1]++;
            count[mesh.edges[2 * e + 1] + 1]++;
        }
        for (long i = 0; i < n; i++) count[i + 1] += count[i];
        start = count;
        if (n > INT32_MAX || ne > INT32_MAX) throw std::invalid_argument("mesh too large for 32-bit indices");
        edge.resize(2 * ne);
        other.resize(2 * ne);
        sign.resize(2 * ne);
        std::vector<long> fill(count.begin(), count.end() - 1);
        for (long e = 0; e < ne; e++) {
            const long i = mesh.edges[2 * e], j = mesh.edges[2 * e + 1];
            edge[fill[i]] = (int32_t)e, other[fill[i]] = (int32_t)j, sign[fill[i]++] = 1;
            edge[fill[j]] = (int32_t)e, other[fill[j]] = (int32_t)i, sign[fill[j]++] = -1;
        }
    }

    size_t memory_bytes() const {
        return start.capacity() * sizeof(long) + (edge.capacity() + other.capacity()) * sizeof(int32_t) +
               sign.capacity() * sizeof(int8_t);
    }
};

// the dual face of edge e, area-weighted, from its first node to its second
template <int D>
Vec<D> edge_normal(const DualMesh& mesh, long e) {
    Vec<D> n;
    for (int k = 0; k < D; k++) n[k] = mesh.edge_normal[D * e + k];
    return n;
}

// x_j - x_i
template <int D>
Vec<D> node_delta(const DualMesh& mesh, long i, long j) {
    Vec<D> d;
    for (int k = 0; k < D; k++) d[k] = mesh.x[D * j + k] - mesh.x[D * i + k];
    return d;
}

template <int D>
Vec<D> boundary_normal(const BoundaryNode& b) {
    Vec<D> n;
    for (int k = 0; k < D; k++) n[k] = b.normal[k];
    return n;
}

}  // namespace cfd
