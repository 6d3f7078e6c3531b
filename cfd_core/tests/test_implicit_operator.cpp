// implicit_operator.hpp: the upwind form solved by many sweeps inverts the first-order residual's
// Jacobian (by differences of R) plus V / dtau, to the bfloat16 storage's accuracy; the Rusanov
// form's sweeps converge, to a cruder operator's solution.
#include "boundary_fluxes.hpp"
#include "check.hpp"
#include "fields.hpp"
#include "implicit_operator.hpp"
#include "meshes.hpp"

using namespace cfd;
using namespace cfd::test;

constexpr int D = 2, V = 4;

static std::vector<double> wavy(const double* x) {
    std::vector<double> w = free_stream<D, V>(3.0);
    w[0] += 0.1 * std::sin(3.0 * x[0] + x[1]);
    w[2] += 0.05 * std::cos(2.0 * x[1]);
    w[3] *= 1.0 + 0.2 * x[0] * x[1];
    return w;
}

int main() {
    const DualMesh mesh = rectangle(10, 8, 1.0, 1.0, 0.2).dual();
    Fields<D, V> f(mesh);
    f.set(wavy);
    std::vector<double> w_inf = free_stream<D, V>(3.0);
    State<D> far;
    for (int v = 0; v < V; v++) far[v] = w_inf[v];
    const InviscidFlux<D, V> inviscid(riemann_solver<D>("roe"), 0.05, 1);
    const BoundaryFluxes<D, V> boundary(mesh, {"wall", "farfield"}, f.gas, far, riemann_solver<D>("roe"), 0.05);
    const TimeDerivative<D, V> steady;
    Residual<D, V> residual(mesh);
    residual.add_term(&inviscid);
    residual.add_term(&boundary);
    residual.evaluate(f.view());
    const std::vector<double> r0 = residual.residual, radius = residual.radius;
    const long size = V * mesh.n_nodes;
    const double cfl = 5.0;
    // b = (V / dtau + dR/dq) dq for a smooth dq, dR/dq by one-sided differences of R (order 1)
    std::vector<double> dq(size), b(size), q0 = f.q;
    for (long k = 0; k < size; k++) dq[k] = 1e-2 * std::sin(0.37 * k) * std::fabs(q0[k] + 0.1);
    const double h = 1e-7;
    for (long k = 0; k < size; k++) f.q[k] = q0[k] + h * dq[k];
    f.update_primitive();
    residual.evaluate(f.view());
    for (long i = 0; i < mesh.n_nodes; i++)
        for (int v = 0; v < V; v++) {
            const long c = V * i + v;
            b[c] = radius[i] / cfl * dq[c] + (residual.residual[c] - r0[c]) / h;
        }
    f.q = q0;
    f.update_primitive();
    residual.evaluate(f.view());
    ImplicitOperator<D, V> op(mesh, f.graph);
    op.assemble(OperatorForm::upwind, cfl, f.view(), residual, inviscid, boundary, steady);
    std::vector<double> x(size), previous(size);
    op.sweep(SweepBlocks(mesh.n_nodes, 1), 60, f.view(), residual, b.data(), 1.0, x.data(), previous.data());
    double error = 0.0, scale = 0.0;
    for (long k = 0; k < size; k++) error = std::fmax(error, std::fabs(x[k] - dq[k])), scale = std::fmax(scale, std::fabs(dq[k]));
    check_below("upwind form: the sweeps invert V / dtau + dR/dq (first order)", error / scale, 1e-2);
    // the Rusanov form is another operator; its sweeps converge to its own solution
    op.assemble(OperatorForm::rusanov, cfl, f.view(), residual, inviscid, boundary, steady);
    std::vector<double> x40(size), x80(size);
    op.sweep(SweepBlocks(mesh.n_nodes, 4), 40, f.view(), residual, b.data(), 1.0, x40.data(), previous.data());
    op.sweep(SweepBlocks(mesh.n_nodes, 4), 80, f.view(), residual, b.data(), 1.0, x80.data(), previous.data());
    double change = 0.0, rusanov = 0.0;
    for (long k = 0; k < size; k++) change = std::fmax(change, std::fabs(x80[k] - x40[k])), rusanov = std::fmax(rusanov, std::fabs(x80[k] - dq[k]));
    check_below("Rusanov form: the sweeps converge", change / scale, 1e-10);
    check(rusanov / scale > 10 * error / scale, "Rusanov form: a cruder Jacobian than the upwind one", rusanov / scale);
    return summary();
}
