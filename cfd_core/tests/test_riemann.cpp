// riemann.hpp and riemann/*.hpp: every registered Riemann solver is consistent (F(w, w) = F(w)),
// rotation invariant and exact at a stationary contact; Roe captures a stationary shock exactly
// (Rankine-Hugoniot) and its entropy fix leaves a supersonic jump upwind; HLLC is exact at a moving
// contact; the table's names and their codes.
#include "check.hpp"
#include "riemann.hpp"

using namespace cfd;
using namespace cfd::test;

int main() {
    const Gas gas;
    const double g = gas.gamma;
    const std::vector<std::string> names = riemann_solver_names();
    check(names == std::vector<std::string>{"roe", "hllc"}, "the table: roe (code 0), hllc (code 1)");
    check(riemann_solver<2>("roe") == &roe_flux<2> && riemann_solver<3>("hllc") == &hllc_flux<3> &&
              riemann_solver<2>("rusanov") == nullptr,
          "found by name, nullptr for an unknown name");
    for (const auto& entry : riemann_solvers<3>()) {
        const std::string name = entry.name;
        const State<3> w{1.2, 0.3, -0.4, 0.5, 0.9};
        const Vec<3> n{0.3, -0.7, 0.4};
        check_below(name + " flux consistent", max_difference(entry.flux(w, w, n, gas, 0.1), euler_flux<3>(w, n, gas), 5), 1e-14);
    }
    for (const auto& entry : riemann_solvers<2>()) {
        const std::string name = entry.name;
        // a stationary contact (same pressure, no normal velocity, different densities and tangential
        // velocities): F = [0, p n, 0] (HLLC's star state is exercised: S_M = 0)
        const State<2> left{1.0, 0.0, 0.3, 0.7}, right{0.25, 0.0, -0.5, 0.7};
        const Vec<2> x{2.0, 0.0};
        const State<2> exact{0.0, 0.7 * 2.0, 0.0, 0.0};
        check_below(name + " flux exact at a stationary contact", max_difference(entry.flux(left, right, x, gas, 0.0), exact, 4), 1e-14);
        // rotating the states and the normal rotates the flux (30 deg)
        const double c = std::cos(0.5235987755982988), s = std::sin(0.5235987755982988);
        const State<2> a{1.0, 0.5, 0.1, 0.8}, b{0.8, 0.3, -0.2, 0.6};
        const Vec<2> nn{0.6, 0.8};
        auto rotate = [&](const State<2>& v) { return State<2>{v[0], c * v[1] - s * v[2], s * v[1] + c * v[2], v[3]}; };
        const Vec<2> rn{c * nn[0] - s * nn[1], s * nn[0] + c * nn[1]};
        const State<2> f = entry.flux(a, b, nn, gas, 0.1), fr = entry.flux(rotate(a), rotate(b), rn, gas, 0.1);
        const State<2> expected{f[0], c * f[1] - s * f[2], s * f[1] + c * f[2], f[3]};
        check_below(name + " flux rotation invariant", max_difference(fr, expected, 4), 1e-14);
    }
    {  // a stationary normal shock at M1 = 2 (Rankine-Hugoniot): Roe's flux is the exact flux
        const double M1 = 2.0, rho1 = 1.0, p1 = 1.0 / g, u1 = M1;
        const double rho2 = rho1 * (g + 1) * M1 * M1 / ((g - 1) * M1 * M1 + 2);
        const double p2 = p1 * (1 + 2 * g / (g + 1) * (M1 * M1 - 1));
        const double u2 = rho1 * u1 / rho2;
        const State<2> left{rho1, u1, 0.0, p1}, right{rho2, u2, 0.0, p2};
        const Vec<2> x{1.0, 0.0};
        check_below("the shock states satisfy Rankine-Hugoniot", max_difference(euler_flux<2>(left, x, gas), euler_flux<2>(right, x, gas), 4), 1e-13);
        check_below("roe captures a stationary shock exactly", max_difference(roe_flux<2>(left, right, x, gas, 0.0), euler_flux<2>(left, x, gas), 4), 1e-13);
    }
    {
        const Vec<2> x{2.0, 0.0};
        // a moving contact (u = 0.4 both sides): HLLC is exact, F = F(left) = F(right)
        const State<2> l2{1.0, 0.4, 0.3, 0.7}, r2{0.25, 0.4, 0.3, 0.7};
        check_below("hllc flux exact at a moving contact", max_difference(hllc_flux<2>(l2, r2, x, gas, 0.0), euler_flux<2>(l2, x, gas), 4), 1e-14);
        // Harten's fix changes only |lambda| < delta: at a strong jump in supersonic flow (all
        // eigenvalues far from 0) Roe with delta = 0.1 is the upwind flux F(left)
        const State<2> fast_l{1.0, 3.0, 0.0, 0.7}, fast_r{1.1, 3.05, 0.1, 0.8};
        check_below("roe with the entropy fix is upwind at Mach 3", max_difference(roe_flux<2>(fast_l, fast_r, x, gas, 0.1), euler_flux<2>(fast_l, x, gas), 4), 1e-13);
    }
    return summary();
}
