// dual_mesh.hpp: the median dual's volumes fill the domain (of triangles, quadrilaterals, tetrahedra), every cell closes (sum of its edge and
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
    // quadrilaterals: no diagonal edges; on even squares each interior node's cell is its square and
    // the face between two nodes side by side has the spacing across it as its area
    closure(quadrilaterals(6, 4, 2.0, 1.0, 0.2).dual(), "2D quadrilaterals", 2.0);
    {
        const DualMesh q = quadrilaterals(4, 2, 2.0, 1.0).dual();
        check(q.n_nodes == 15 && q.n_edges() == 22, "4 x 2 quadrilaterals: 15 nodes, 22 edges (no diagonals)", q.n_edges());
        check_below("quadrilaterals: an interior node's cell is its square (0.5 x 0.5)", std::fabs(q.volume[6] - 0.25), 1e-15);
        double worst = 0.0;
        for (long e = 0; e < q.n_edges(); e++) {
            // an edge along x has its face across x, of the spacing in y (0.5), half that on the boundary
            const long i = q.edges[2 * e];
            const bool along_x = q.edges[2 * e + 1] == i + 1;
            const bool on_edge = along_x ? (q.x[2 * i + 1] == 0.0 || q.x[2 * i + 1] == 1.0)
                                         : (q.x[2 * i] == 0.0 || q.x[2 * i] == 2.0);
            const double area = on_edge ? 0.25 : 0.5;
            const double nx = q.edge_normal[2 * e], ny = q.edge_normal[2 * e + 1];
            worst = std::fmax(worst, along_x ? std::fabs(nx - area) + std::fabs(ny) : std::fabs(ny - area) + std::fabs(nx));
        }
        check_below("quadrilaterals: each face normal along its edge, of the spacing across it", worst, 1e-15);
    }
    {
        // a triangle among quadrilaterals (its last node repeated) is the triangle's median dual
        TestMesh mixed = rectangle(3, 2, 1.0, 1.0, 0.15);
        const DualMesh simplices = mixed.dual();
        std::vector<long> padded;
        for (size_t e = 0; e < mixed.elements.size(); e += 3)
            for (long v : {mixed.elements[e], mixed.elements[e + 1], mixed.elements[e + 2], mixed.elements[e + 2]})
                padded.push_back(v);
        mixed.elements = padded;
        mixed.element_nodes = 4;
        const DualMesh as_quadrilaterals = mixed.dual();
        double worst = 0.0;
        for (size_t k = 0; k < simplices.edge_normal.size(); k++)
            worst = std::fmax(worst, std::fabs(simplices.edge_normal[k] - as_quadrilaterals.edge_normal[k]));
        for (long i = 0; i < simplices.n_nodes; i++)
            worst = std::fmax(worst, std::fabs(simplices.volume[i] - as_quadrilaterals.volume[i]));
        check(as_quadrilaterals.n_edges() == simplices.n_edges() && worst == 0.0,
              "triangles given as quadrilaterals with a repeated node: the same dual, bit for bit", worst);
    }
    {
        TestMesh dart = quadrilaterals(2, 2);  // node 4, the middle, pulled past its cell's diagonal
        dart.x[2 * 4] = 0.05, dart.x[2 * 4 + 1] = 0.05;
        check_throws("a non-convex quadrilateral", "is not convex", [&] { dart.dual(); });
        TestMesh reflex = quadrilaterals(1, 1, 4.0, 4.0);  // (0,0) (4,0) (1.9,1.9) (0,4): its dual parts all positive
        reflex.x[2 * 3] = 1.9, reflex.x[2 * 3 + 1] = 1.9;
        check_throws("a quadrilateral with a reflex corner", "is not convex", [&] { reflex.dual(); });
        TestMesh repeated = quadrilaterals(2, 2);
        repeated.elements[1] = repeated.elements[0];
        check_throws("a quadrilateral repeating a node other than its last", "repeats a node", [&] { repeated.dual(); });
        TestMesh five = quadrilaterals(2, 2);
        five.element_nodes = 5;
        check_throws("five nodes per element", "5 nodes per element", [&] { five.dual(); });
    }
    {
        TestMesh open = rectangle(2, 2);
        open.faces.resize(open.faces.size() - 2);
        open.tags.pop_back();
        check_throws("a missing boundary face", "does not close", [&] { open.dual(); });
    }
    return summary();
}
