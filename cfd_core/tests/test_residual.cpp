// residual.hpp and its terms (inviscid_flux, boundary_fluxes, time_derivative): a uniform stream is
// preserved to round-off by every Riemann solver, gradient and order, in 2D and 3D; a wall parallel
// to the stream changes nothing; a term of the test's own joins the sum without changing the
// others'; with a further equation per node the Euler part is bitwise the same; the time
// derivative adds V (c0 q + c1 q_n + c2 q_nm1) / dt.
#include "boundary_fluxes.hpp"
#include "check.hpp"
#include "fields.hpp"
#include "gradients.hpp"
#include "inviscid_flux.hpp"
#include "limiter.hpp"
#include "meshes.hpp"
#include "time_derivative.hpp"

using namespace cfd;
using namespace cfd::test;

// a node source of the test's own: s on each node's every variable, times its volume
template <int D, int V>
class ConstantSource final : public Term<D, V> {
  public:
    explicit ConstantSource(double s) : s_(s) {}
    void add_node_residual(const Flow<D, V>& flow, double* residual) const override {
        for (long i = 0; i < flow.mesh.n_nodes; i++)
            for (int v = 0; v < V; v++) residual[V * i + v] += s_ * flow.mesh.volume[i];
    }

  private:
    double s_;
};

// R of the fields with the inviscid flux and the boundary conditions (order 2: gradients, limiter)
template <int D, int V>
std::vector<double> residual_of(Fields<D, V>& f, const std::vector<std::string>& conditions, const std::string& flux,
                                const std::string& gradient, int order, const Term<D, V>* extra = nullptr,
                                double alpha_deg = 2.0) {
    if (order == 2) {
        make_gradients<D, V>(gradient, f.mesh, f.graph)->compute(f.w.data(), f.gradient.data());
        VenkatakrishnanLimiter<D, V>(f.mesh, f.graph, 5.0).compute(f.w.data(), f.gradient.data(), f.limiter.data());
    }
    std::vector<double> w_inf = free_stream<D, V>(alpha_deg);
    State<D> far;
    for (int v = 0; v < D + 2; v++) far[v] = w_inf[v];
    const InviscidFlux<D, V> inviscid(riemann_solver<D>(flux), 0.05, order);
    const BoundaryFluxes<D, V> boundary(f.mesh, conditions, f.gas, far, riemann_solver<D>(flux), 0.05);
    Residual<D, V> residual(f.mesh);
    residual.add_term(&inviscid);
    residual.add_term(&boundary);
    if (extra) residual.add_term(extra);
    residual.evaluate(f.view());
    return residual.residual;
}

template <int D, int V>
void uniform_stream(const TestMesh& test_mesh, const std::string& what) {
    const DualMesh mesh = test_mesh.dual();
    Fields<D, V> f(mesh);
    for (const std::string& flux : riemann_solver_names())
        for (const std::string& gradient : gradient_names())
            for (int order : {1, 2}) {
                f.set([](const double*) { return free_stream<D, V>(); });
                const std::vector<double> r = residual_of<D, V>(f, {"farfield", "farfield"}, flux, gradient, order);
                double worst = 0.0;
                for (double x : r) worst = std::fmax(worst, std::fabs(x));
                check_below(what + ", " + flux + ", " + gradient + ", order " + std::to_string(order) +
                                ": a uniform stream is preserved", worst, 1e-13);
            }
    // a wall under a stream parallel to it: the stream is a solution
    f.set([](const double*) { return free_stream<D, V>(0.0); });
    const std::vector<double> r = residual_of<D, V>(f, {"wall", "farfield"}, "roe", "least_squares", 2, nullptr, 0.0);
    double worst = 0.0;
    for (double x : r) worst = std::fmax(worst, std::fabs(x));
    check_below(what + ": a wall parallel to the stream changes nothing", worst, 1e-13);
}

// a flow that is not uniform, to compare residuals on
template <int D, int V>
std::vector<double> wavy(const double* x) {
    std::vector<double> w = free_stream<D, V>();
    w[0] += 0.1 * std::sin(3.0 * x[0] + x[D - 1]);
    w[1] += 0.05 * std::cos(2.0 * x[D - 1]);
    w[D + 1] *= 1.0 + 0.2 * x[0] * x[D - 1];
    for (int v = D + 2; v < V; v++) w[v] = 0.3 + x[0];
    return w;
}

int main() {
    uniform_stream<2, 4>(rectangle(8, 6, 1.0, 1.0, 0.2), "2D");
    uniform_stream<3, 5>(box(3, 0.1), "3D");
    const DualMesh mesh = rectangle(8, 6, 1.0, 1.0, 0.2).dual();
    {  // a term of the test's own adds exactly its own contribution
        Fields<2, 4> f(mesh);
        f.set(wavy<2, 4>);
        const std::vector<double> base = residual_of<2, 4>(f, {"wall", "farfield"}, "hllc", "green_gauss", 2);
        const ConstantSource<2, 4> source(0.25);
        const std::vector<double> sum = residual_of<2, 4>(f, {"wall", "farfield"}, "hllc", "green_gauss", 2, &source);
        double gap = 0.0;
        for (long i = 0; i < mesh.n_nodes; i++)
            for (int v = 0; v < 4; v++) gap = std::fmax(gap, std::fabs(sum[4 * i + v] - (base[4 * i + v] + 0.25 * mesh.volume[i])));
        check_below("a new term adds its contribution and changes no other", gap, 0.0);
    }
    {  // a further equation per node: the Euler part is the same bits; the further one gets no flux
       // from the Euler terms
        Fields<2, 4> euler(mesh);
        Fields<2, 5> more(mesh);
        euler.set(wavy<2, 4>);
        more.set(wavy<2, 5>);
        const std::vector<double> r4 = residual_of<2, 4>(euler, {"wall", "farfield"}, "roe", "least_squares", 2);
        const std::vector<double> r5 = residual_of<2, 5>(more, {"wall", "farfield"}, "roe", "least_squares", 2);
        bool same = true;
        double further = 0.0;
        for (long i = 0; i < mesh.n_nodes; i++) {
            for (int v = 0; v < 4; v++) same = same && r4[4 * i + v] == r5[5 * i + v];
            further = std::fmax(further, std::fabs(r5[5 * i + 4]));
        }
        check(same, "V = D + 3: the Euler equations' residual bitwise that of V = D + 2");
        check_below("V = D + 3: the further equation untouched by the Euler terms", further, 0.0);
    }
    {  // the time derivative: V (c0 q + c1 q_n + c2 q_nm1) / dt added to each node
        Fields<2, 4> f(mesh);
        f.set(wavy<2, 4>);
        const std::vector<double> base = residual_of<2, 4>(f, {"wall", "farfield"}, "roe", "least_squares", 1);
        std::vector<double> q_n(f.q.size()), q_nm1(f.q.size());
        for (size_t k = 0; k < q_n.size(); k++) q_n[k] = 0.9 * f.q[k], q_nm1[k] = 0.7 * f.q[k];
        TimeDerivative<2, 4> time;
        const double bdf2[3] = {1.5, -2.0, 0.5}, dt = 0.3;
        time.set(dt, bdf2, q_n.data(), q_nm1.data(), q_n.size());
        const std::vector<double> r = residual_of<2, 4>(f, {"wall", "farfield"}, "roe", "least_squares", 1, &time);
        double gap = 0.0;
        for (long i = 0; i < mesh.n_nodes; i++)
            for (int v = 0; v < 4; v++) {
                const long c = 4 * i + v;
                const double expected = base[c] + mesh.volume[i] / dt * (1.5 * f.q[c] - 2.0 * q_n[c] + 0.5 * q_nm1[c]);
                gap = std::fmax(gap, std::fabs(r[c] - expected) / (1.0 + std::fabs(expected)));
            }
        check_below("the time derivative term (BDF2)", gap, 1e-14);
        check(time.active() && time.diagonal(2.0) == 1.5 * 2.0 / dt, "its diagonal c0 V / dt");
        time.set(0.0, bdf2, nullptr, nullptr, 0);
        check(!time.active() && time.diagonal(2.0) == 0.0, "dt = 0 turns it off");
    }
    return summary();
}
