// mesh_modes.hpp: the wall's nodes move with the mode and the far field's do not; every other node
// moves by a weighted mean (inside the range of the wall's displacements); a symmetry plane's nodes
// stay in it; the mesh at q is x0 + q d; a mode's amplitude limit is where the first element turns
// over, against a scan of the elements' measures.
#include <cmath>

#include "check.hpp"
#include "dual_faces.hpp"
#include "meshes.hpp"
#include "mesh_modes.hpp"

using namespace cfd;
using namespace cfd::test;

// the smallest |s| on a grid of step h at which an element of x0 + s d (mode m) is not of the mesh's orientation
static double scanned_limit(const DualTopology& t, const MeshModes& modes, int m, double h) {
    const int D = t.dim, nv = D + 1;
    for (double s = h;; s += h)
        for (double sign : {1.0, -1.0})
            for (long e = 0; e < t.n_elements(); e++) {
                dual::Point p[4];
                for (int a = 0; a < nv; a++)
                    for (int k = 0; k < 3; k++) {
                        const long i = t.elements[nv * e + a];
                        p[a][k] = k < D ? modes.x0[D * i + k] + sign * s * modes.d[((long)modes.modes * i + m) * D + k] : 0.0;
                    }
                if (t.reference_sign * dual::signed_measure(D, p) <= 0.0) return s;
            }
}

int main() {
    const TestMesh m = rectangle(10, 6, 2.0, 1.0, 0.2);
    const DualMesh mesh = m.dual();
    const long nb = (long)mesh.boundary.size();
    std::vector<double> wall(nb * 1 * 2, 0.0);
    for (long k = 0; k < nb; k++) wall[2 * k + 1] = 0.1 * std::sin(3.14159265358979 * mesh.x[2 * mesh.boundary[k].node] / 2.0);
    const MeshModes modes = interpolate_mesh_modes(mesh, {TagMotion::moves, TagMotion::fixed}, 1, wall.data());
    double wall_error = 0.0, fixed = 0.0, outside = 0.0;
    std::vector<int> kind(m.nodes, 0);
    for (long k = 0; k < nb; k++) {  // a wall's node (1) before a far field's (2)
        int& k_node = kind[mesh.boundary[k].node];
        k_node = mesh.boundary[k].tag == 0 ? 1 : (k_node == 1 ? 1 : 2);
    }
    for (long k = 0; k < nb; k++)
        if (mesh.boundary[k].tag == 0) wall_error = std::fmax(wall_error, std::fabs(modes.d[2 * mesh.boundary[k].node + 1] - wall[2 * k + 1]));
    for (long i = 0; i < m.nodes; i++) {
        if (kind[i] == 2) fixed = std::fmax(fixed, std::fabs(modes.d[2 * i]) + std::fabs(modes.d[2 * i + 1]));
        if (kind[i] == 0) outside = std::fmax(outside, std::fmax(-modes.d[2 * i + 1], modes.d[2 * i + 1] - 0.1) + std::fabs(modes.d[2 * i]));
    }
    check_below("the wall's nodes move with the mode", wall_error, 0.0);
    check_below("the far field's nodes do not move", fixed, 0.0);
    check_below("the other nodes move within the wall's range (y in [0, 0.1], x 0)", outside, 0.0);
    {
        const double q = 0.37;
        std::vector<double> x;
        modes.positions(&q, x);
        check_below("the mesh at q is x0 + q d", std::fabs(x[2 * 20 + 1] - (m.x[2 * 20 + 1] + q * modes.d[2 * 20 + 1])), 0.0);
    }
    {  // the far field (tag 1) as a symmetry plane: its nodes slide along their faces
        const MeshModes sliding = interpolate_mesh_modes(mesh, {TagMotion::moves, TagMotion::slides}, 1, wall.data());
        double off_plane = 0.0;
        for (const BoundaryNode& b : mesh.boundary) {
            if (b.tag != 1 || kind[b.node] == 1) continue;
            const double* d = &sliding.d[2 * b.node];
            const double area = std::hypot(b.normal[0], b.normal[1]);
            const bool corner = std::fabs(std::fabs(b.normal[0]) - std::fabs(b.normal[1])) < 1e-9 * area;
            if (!corner) off_plane = std::fmax(off_plane, std::fabs(d[0] * b.normal[0] + d[1] * b.normal[1]) / area);
        }
        check_below("a symmetry plane's nodes keep to it", off_plane, 1e-15);
    }
    const DualTopology topology = dual_topology(mesh, (long)m.elements.size() / 3, m.elements.data(), (long)m.tags.size(),
                                                m.faces.data(), m.tags.data());
    const double limit = amplitude_limits(topology, modes)[0], h = 1e-4 * limit;
    const double scanned = scanned_limit(topology, modes, 0, h);
    check(limit > 0.5 && std::fabs(scanned - limit) <= h, "2D: the amplitude limit is where the scan finds the first inverted element (|limit - scan|)",
          std::fabs(scanned - limit), h);
    const TestMesh c = box(3, 0.1);
    const DualMesh cube = c.dual();
    std::vector<double> bulge(cube.boundary.size() * 3, 0.0);
    for (size_t k = 0; k < cube.boundary.size(); k++) {
        const double* x = &cube.x[3 * cube.boundary[k].node];
        bulge[3 * k + 2] = 0.1 * std::sin(3.14159265358979 * x[0]) * std::sin(3.14159265358979 * x[1]);
    }
    const MeshModes modes3 = interpolate_mesh_modes(cube, {TagMotion::moves, TagMotion::fixed}, 1, bulge.data());
    const DualTopology topology3 = dual_topology(cube, (long)c.elements.size() / 4, c.elements.data(), (long)c.tags.size(),
                                                 c.faces.data(), c.tags.data());
    const double limit3 = amplitude_limits(topology3, modes3)[0], h3 = 1e-4 * limit3;
    const double scanned3 = scanned_limit(topology3, modes3, 0, h3);
    check(std::fabs(scanned3 - limit3) <= h3, "3D: the amplitude limit against the scan", std::fabs(scanned3 - limit3), h3);
    {
        std::vector<double> broken = wall;
        broken[1] = std::nan("");
        for (long k = 0; k < nb; k++)
            if (mesh.boundary[k].tag == 0) broken[2 * k + 1] = std::nan("");
        check_throws("a wall displacement that is not finite", "is not finite",
                     [&] { interpolate_mesh_modes(mesh, {TagMotion::moves, TagMotion::fixed}, 1, broken.data()); });
    }
    check_throws("no moving tag", "no boundary tag moves",
                 [&] { interpolate_mesh_modes(mesh, {TagMotion::fixed, TagMotion::fixed}, 1, wall.data()); });
    return summary();
}
