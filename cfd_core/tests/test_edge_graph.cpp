// edge_graph.hpp: every edge listed at both its nodes with opposite signs and the other node, in
// the order of the edges (the fixed order of every gather); the geometry accessors.
#include "check.hpp"
#include "edge_graph.hpp"
#include "meshes.hpp"

using namespace cfd;
using namespace cfd::test;

int main() {
    const DualMesh mesh = rectangle(4, 3, 1.0, 1.0, 0.1).dual();
    const EdgeGraph graph(mesh);
    std::vector<int> seen(mesh.n_edges(), 0);
    bool consistent = graph.start.front() == 0 && graph.start.back() == 2 * mesh.n_edges(), ordered = true;
    for (long i = 0; i < mesh.n_nodes; i++)
        for (long k = graph.start[i]; k < graph.start[i + 1]; k++) {
            const long e = graph.edge[k], first = mesh.edges[2 * e], second = mesh.edges[2 * e + 1];
            consistent = consistent && (graph.sign[k] > 0 ? first == i && second == graph.other[k]
                                                          : second == i && first == graph.other[k]);
            seen[e] += graph.sign[k] > 0 ? 1 : 2;
            if (k > graph.start[i]) ordered = ordered && graph.edge[k - 1] < graph.edge[k];
        }
    bool twice = true;
    for (int s : seen) twice = twice && s == 3;
    check(consistent, "each entry's sign and other node agree with the edge");
    check(twice, "each edge once at its first node (+1) and once at its second (-1)");
    check(ordered, "a node's entries in the order of the edges");
    const Vec<2> d = node_delta<2>(mesh, mesh.edges[0], mesh.edges[1]), n = edge_normal<2>(mesh, 0);
    check(d[0] * n[0] + d[1] * n[1] > 0.0, "the edge normal points from the first node to the second");
    return summary();
}
