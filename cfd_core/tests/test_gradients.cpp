// gradients.hpp: least squares exact for a linear field at every node, Green-Gauss on the median
// dual exact at the interior nodes, in 2D and 3D and with a further equation per node (V = D + 3);
// the methods by name.
#include "check.hpp"
#include "fields.hpp"
#include "gradients.hpp"
#include "meshes.hpp"

using namespace cfd;
using namespace cfd::test;

// w_v = v + 1 + sum_a (v + a + 1) x_a / 3 for each variable v: the error of each method's gradient,
// at every node and at the interior nodes (those without a boundary entry)
template <int D, int V>
void linear_field(const TestMesh& test_mesh, const std::string& what) {
    const DualMesh mesh = test_mesh.dual();
    const EdgeGraph graph(mesh);
    std::vector<double> w(V * mesh.n_nodes), gradient(V * D * mesh.n_nodes);
    for (long i = 0; i < mesh.n_nodes; i++)
        for (int v = 0; v < V; v++) {
            w[V * i + v] = v + 1.0;
            for (int a = 0; a < D; a++) w[V * i + v] += (v + a + 1.0) * mesh.x[D * i + a] / 3.0;
        }
    std::vector<char> on_boundary(mesh.n_nodes, 0);
    for (const BoundaryNode& b : mesh.boundary) on_boundary[b.node] = 1;
    for (const std::string& name : gradient_names()) {
        make_gradients<D, V>(name, mesh, graph)->compute(w.data(), gradient.data());
        double everywhere = 0.0, inside = 0.0;
        for (long i = 0; i < mesh.n_nodes; i++)
            for (int v = 0; v < V; v++)
                for (int a = 0; a < D; a++) {
                    const double error = std::fabs(gradient[(V * i + v) * D + a] - (v + a + 1.0) / 3.0);
                    everywhere = std::fmax(everywhere, error);
                    if (!on_boundary[i]) inside = std::fmax(inside, error);
                }
        if (name == "least_squares") check_below(what + ": least squares exact for a linear field", everywhere, 1e-12);
        else check_below(what + ": " + name + " exact for a linear field inside", inside, 1e-12);
    }
}

int main() {
    check(gradient_names() == std::vector<std::string>{"least_squares", "green_gauss"}, "the table: least_squares (0), green_gauss (1)");
    const DualMesh mesh = rectangle(2, 2).dual();
    const EdgeGraph graph(mesh);
    check(make_gradients<2, 4>("green_gauss", mesh, graph) != nullptr && make_gradients<2, 4>("weighted", mesh, graph) == nullptr,
          "made by name, nullptr for an unknown name");
    linear_field<2, 4>(rectangle(7, 5, 1.0, 0.7, 0.25), "2D");
    linear_field<3, 5>(box(3, 0.12), "3D");
    linear_field<2, 5>(rectangle(6, 6, 1.0, 1.0, 0.2), "2D with a further equation");
    return summary();
}
