// dual_geometry.hpp: the geometry of the mesh at rest is build_dual_mesh's, bit for bit; moved, every
// cell still closes (the same bits on any number of threads); the volumes the faces sweep add up to each cell's volume change (the identity the
// geometric conservation law is built on), in 2D and 3D; an inverted element is named.
#include <cmath>

#include "check.hpp"
#include "dual_geometry.hpp"
#include "meshes.hpp"

using namespace cfd;
using namespace cfd::test;

// a smooth motion of every node, boundary nodes included
static std::vector<double> moved(const TestMesh& m, double size) {
    std::vector<double> x = m.x;
    for (long i = 0; i < m.nodes; i++) {
        const double* p = &m.x[m.dim * i];
        for (int a = 0; a < m.dim; a++)
            x[m.dim * i + a] += size * std::sin(2.0 * p[0] + 1.3 * a) * std::cos(1.7 * p[1] - 0.4 * a) *
                                (m.dim == 3 ? std::cos(0.9 * p[2] + a) : 1.0);
    }
    return x;
}

static void check_geometry(const TestMesh& m, const std::string& what) {
    const DualMesh rest = m.dual();
    const DualTopology topology = dual_topology(rest, (long)m.elements.size() / (m.dim + 1), m.elements.data(),
                                                (long)m.tags.size(), m.faces.data(), m.tags.data());
    DualMesh same = rest;
    update_dual_geometry(topology, m.x.data(), same);
    bool identical = same.edge_normal == rest.edge_normal && same.volume == rest.volume;
    for (size_t k = 0; k < rest.boundary.size(); k++) identical = identical && same.boundary[k].normal == rest.boundary[k].normal;
    check(identical, what + ": at rest, the geometry is build_dual_mesh's bit for bit");

    const std::vector<double> x1 = moved(m, 0.02);
    DualMesh next = rest;
    update_dual_geometry(topology, x1.data(), next);
    const DualMesh rebuilt = build_dual_mesh(m.dim, m.nodes, x1.data(), (long)m.elements.size() / (m.dim + 1),
                                             m.elements.data(), (long)m.tags.size(), m.faces.data(), m.tags.data());
    check_below(what + ": moved, the edge normals are those of the mesh built there",
                max_difference(next.edge_normal, rebuilt.edge_normal, rebuilt.edge_normal.size()), 1e-15);

    std::vector<double> edge, boundary;
    swept_volumes(topology, m.x.data(), x1.data(), edge, boundary);
    {  // the parts are gathered in element order: the same bits on one thread and two
        set_threads(1);
        DualMesh one = rest;
        update_dual_geometry(topology, x1.data(), one);
        std::vector<double> edge_one, boundary_one;
        swept_volumes(topology, m.x.data(), x1.data(), edge_one, boundary_one);
        set_threads(2);
        check(one.edge_normal == next.edge_normal && one.volume == next.volume && edge_one == edge,
              what + ": the same bits on 1 and 2 threads");
    }
    std::vector<double> change(m.nodes, 0.0);
    for (long e = 0; e < rest.n_edges(); e++) change[rest.edges[2 * e]] += edge[e], change[rest.edges[2 * e + 1]] -= edge[e];
    for (size_t k = 0; k < rest.boundary.size(); k++) change[rest.boundary[k].node] += boundary[k];
    double worst = 0.0, largest = 0.0;
    for (long i = 0; i < m.nodes; i++) {
        worst = std::fmax(worst, std::fabs(change[i] - (next.volume[i] - rest.volume[i])) / rest.volume[i]);
        largest = std::fmax(largest, std::fabs(next.volume[i] - rest.volume[i]) / rest.volume[i]);
    }
    check(largest > 1e-3, what + ": the motion changes the volumes (largest relative change)", largest);
    check_below(what + ": each cell's swept volumes add up to its volume change (relative)", worst, 1e-13);
}

int main() {
    check_geometry(rectangle(8, 6, 2.0, 1.0, 0.2), "2D");
    check_geometry(box(3, 0.15), "3D");
    {
        const TestMesh m = rectangle(2, 2);
        const DualMesh rest = m.dual();
        const DualTopology topology = dual_topology(rest, 8, m.elements.data(), (long)m.tags.size(), m.faces.data(), m.tags.data());
        std::vector<double> x = m.x;
        x[2 * 4] += 1.2;  // the centre node beyond its neighbours
        DualMesh broken = rest;
        check_throws("a motion that inverts an element", "is inverted", [&] { update_dual_geometry(topology, x.data(), broken); });
    }
    return summary();
}
