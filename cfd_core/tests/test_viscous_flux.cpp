// viscous_flux.hpp, viscosity.hpp: Sutherland's law against White's tabulated air; the viscous term
// on plane Couette flow (u = a y: the stress is constant, so every interior cell's momentum balance
// is 0 and its energy balance the viscous heating -V mu a^2, exactly: the corrected face gradients and
// the median duals are exact for linear fields) on a moved mesh; Poiseuille's quadratic profile
// (u = y^2: -V mu u'' = -2 mu V) on the regular mesh; a uniform flow with no viscous flux.
#include <cmath>
#include <set>

#include "check.hpp"
#include "fields.hpp"
#include "gradients.hpp"
#include "meshes.hpp"
#include "viscous_flux.hpp"

using namespace cfd;
using namespace cfd::test;

namespace {

constexpr double kGamma = 1.4, kPrandtl = 0.72;

struct Balance {
    double momentum = 0.0, energy = 0.0;  // the largest interior |error| relative to the scale given
};

// the viscous residual of the flow u = (u(y), 0), rho = 1, p = 1 / gamma (T = 1) on `mesh`, with the
// boundary tags' kinds (none: no boundary flux)
template <class Velocity>
std::vector<double> residual(const DualMesh& mesh, const Sutherland& viscosity, Velocity u,
                             std::vector<ViscousBoundary> boundaries = {}) {
    Fields<2, 4> f(mesh);
    f.set([&](const double* x) { return std::vector<double>{1.0, u(x[1]), 0.0, 1.0 / kGamma}; });
    make_gradients<2, 4>("least_squares", mesh, f.graph)->compute(f.w.data(), f.gradient.data());
    ViscousFlux<2, 4> term(viscosity, kPrandtl, boundaries);
    Residual<2, 4> r(mesh);
    r.add_term(&term);
    r.evaluate(f.view());
    return r.residual;
}

std::set<long> boundary_nodes(const DualMesh& mesh) {
    std::set<long> nodes;
    for (const BoundaryNode& b : mesh.boundary) nodes.insert(b.node);
    return nodes;
}

}  // namespace

int main() {
    {  // Sutherland with mu = 1.716e-5 kg/(m s) at 273.15 K and S = 110.4 K against air's tabulated
       // viscosity (Incropera & DeWitt, Fundamentals of Heat and Mass Transfer, Table A.4: 184.6e-7
       // at 300 K, 230.1e-7 at 400 K)
        const Sutherland air{1.716e-5, 110.4 / 273.15};
        const double table[2][2] = {{300.0, 1.846e-5}, {400.0, 2.301e-5}};
        for (const auto& [kelvin, mu] : table)
            check_below("Sutherland's law against air's table at " + std::to_string((int)kelvin) + " K (relative)",
                        std::fabs(air(kelvin / 273.15) / mu - 1.0), 0.01);
        check_below("Sutherland's law at the free stream's temperature is mu_inf", std::fabs(air(1.0) - 1.716e-5), 1e-20);
    }
    const Sutherland viscosity{2e-3, 110.4 / 288.15};  // M / Re = 0.8 / 400
    const double mu = viscosity(1.0);
    {  // Couette on a moved mesh: exact to round-off at every interior node
        const double a = 0.7;
        const TestMesh m = rectangle(12, 10, 1.0, 1.0, 0.25);
        const DualMesh mesh = m.dual();
        const std::vector<double> r = residual(mesh, viscosity, [&](double y) { return a * y; });
        const std::set<long> edge_of_domain = boundary_nodes(mesh);
        Balance worst;
        long interior = 0;
        for (long i = 0; i < mesh.n_nodes; i++) {
            if (edge_of_domain.count(i)) continue;
            interior++;
            const double scale = mu * a * std::sqrt(mesh.volume[i]);  // the stress times a face's length
            worst.momentum = std::fmax(worst.momentum, std::fmax(std::fabs(r[4 * i + 1]), std::fabs(r[4 * i + 2])) / scale);
            worst.energy = std::fmax(worst.energy, std::fabs(r[4 * i + 3] + mesh.volume[i] * mu * a * a) / (mesh.volume[i] * mu * a * a));
            if (r[4 * i] != 0.0) worst.momentum = 1.0;  // no mass flux, ever
        }
        check(interior > 50, "Couette: interior nodes checked", (double)interior);
        check_below("Couette on a moved mesh: each interior cell's momentum balance is 0 (relative to the stress)", worst.momentum, 1e-12);
        check_below("Couette: each interior cell's energy balance is the viscous heating -V mu a^2 (relative)", worst.energy, 1e-11);
    }
    {  // Couette with the boundary faces' flux (the bottom a wall, the rest open): every cell closes,
       // the boundary's too (momentum 0 at every node), and the domain's energy balance is the
       // heating over its area, -mu a^2 (the boundary's work, node by node, exact for a linear u)
        const double a = 0.7;
        const DualMesh mesh = rectangle(12, 10, 1.0, 1.0, 0.25).dual();
        const std::vector<double> r =
            residual(mesh, viscosity, [&](double y) { return a * y; }, {ViscousBoundary::wall, ViscousBoundary::open});
        double momentum = 0.0, energy = 0.0;
        for (long i = 0; i < mesh.n_nodes; i++) {
            momentum = std::fmax(momentum, std::fmax(std::fabs(r[4 * i + 1]), std::fabs(r[4 * i + 2])) /
                                               (mu * a * std::sqrt(mesh.volume[i])));
            energy += r[4 * i + 3];
        }
        check_below("Couette with the boundary flux: every node's momentum balance is 0, the boundary's too", momentum, 1e-12);
        check_below("Couette with the boundary flux: the domain's energy balance is -mu a^2 (relative)",
                    std::fabs(energy / (-mu * a * a) - 1.0), 1e-12);
        const std::vector<double> bare = residual(mesh, viscosity, [&](double y) { return a * y; });
        double through_boundary = 0.0;  // without the boundary flux the boundary cells do not close
        for (long i = 0; i < mesh.n_nodes; i++) through_boundary = std::fmax(through_boundary, std::fabs(bare[4 * i + 1]));
        check(through_boundary > 1e-3 * mu * a * 0.1, "without the boundary flux a boundary cell's momentum is not 0 (the check can fail)",
              through_boundary);
        const std::vector<double> symmetric = residual(mesh, viscosity, [&](double y) { return a * y; },
                                                       {ViscousBoundary::symmetry, ViscousBoundary::symmetry});
        check(symmetric == bare, "symmetry planes carry no viscous flux (the residual is the bare term's, bit for bit)");
    }
    {  // Poiseuille's profile on the regular mesh: away from the boundary every node's least-squares
       // gradient of a quadratic is exact (its stencil is point-symmetric), so the corrected face
       // gradient is exact at the edge's midpoint and the momentum balance is -2 mu V to round-off; in
       // the ring next to the boundary the boundary nodes' one-sided gradients are not (a few percent)
        for (int n : {8, 16}) {
            const DualMesh mesh = rectangle(n, n).dual();
            const std::vector<double> r = residual(mesh, viscosity, [](double y) { return y * y; });
            const std::set<long> edge_of_domain = boundary_nodes(mesh);
            const EdgeGraph graph(mesh);
            double deep = 0.0, ring = 0.0;
            for (long i = 0; i < mesh.n_nodes; i++) {
                if (edge_of_domain.count(i)) continue;
                bool next_to_boundary = false;
                for (long k = graph.start[i]; k < graph.start[i + 1]; k++) next_to_boundary |= edge_of_domain.count(graph.other[k]) > 0;
                const double e = std::fabs(r[4 * i + 1] / (-2.0 * mu * mesh.volume[i]) - 1.0);
                (next_to_boundary ? ring : deep) = std::fmax(next_to_boundary ? ring : deep, e);
            }
            const std::string size = std::to_string(n) + " x " + std::to_string(n);
            check_below("Poiseuille on " + size + ": the momentum balance against -2 mu V away from the boundary (relative)", deep, 1e-12);
            check_below("Poiseuille on " + size + ": the same in the ring next to the boundary (relative)", ring, 0.05);
        }
    }
    {  // a uniform flow carries no viscous flux
        const DualMesh mesh = rectangle(6, 5, 1.0, 1.0, 0.2).dual();
        const std::vector<double> r = residual(mesh, viscosity, [](double) { return 0.8; });
        double largest = 0.0;
        for (double v : r) largest = std::fmax(largest, std::fabs(v));
        check_below("a uniform flow: every residual 0", largest, 1e-15);
    }
    return summary();
}
