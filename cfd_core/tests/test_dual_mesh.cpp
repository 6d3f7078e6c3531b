// dual_mesh.hpp: the median dual's volumes fill the domain, every cell closes (sum of its edge and
// boundary normals 0), and broken meshes are refused with the element or node named.
#include "check.hpp"
#include "meshes.hpp"

using namespace cfd;
using namespace cfd::test;

static void closure(const DualMesh& mesh, const std::string& what, double expected_volume) {
    const int D = mesh.dim;
    std::vector<double> sum(D * mesh.n_nodes, 0.0);
    for (long e = 0; e < mesh.n_edges(); e++)
        for (int a = 0; a < D; a++) {
            sum[D * mesh.edges[2 * e] + a] += mesh.edge_normal[D * e + a];
            sum[D * mesh.edges[2 * e + 1] + a] -= mesh.edge_normal[D * e + a];
        }
    for (const BoundaryNode& b : mesh.boundary)
        for (int a = 0; a < D; a++) sum[D * b.node + a] += b.normal[a];
    double worst = 0.0, volume = 0.0;
    for (double s : sum) worst = std::fmax(worst, std::fabs(s));
    for (double v : mesh.volume) volume += v;
    check_below(what + ": every dual cell closes", worst, 1e-14);
    check_below(what + ": the volumes fill the domain", std::fabs(volume - expected_volume), 1e-13);
}

int main() {
    closure(rectangle(6, 4, 2.0, 1.0, 0.2).dual(), "2D", 2.0);
    closure(box(3, 0.15).dual(), "3D", 1.0);
    const DualMesh mesh = rectangle(2, 2).dual();
    check(mesh.n_nodes == 9 && mesh.n_edges() == 16 && mesh.dim == 2, "2 x 2 squares: 9 nodes, 16 edges");
    {
        TestMesh inverted = rectangle(2, 2);  // element 0 gives the orientation
        std::swap(inverted.elements[3], inverted.elements[4]);
        check_throws("an inverted element", "element 1 is inverted", [&] { inverted.dual(); });
    }
    {
        TestMesh open = rectangle(2, 2);
        open.faces.resize(open.faces.size() - 2);
        open.tags.pop_back();
        check_throws("a missing boundary face", "does not close", [&] { open.dual(); });
    }
    return summary();
}
