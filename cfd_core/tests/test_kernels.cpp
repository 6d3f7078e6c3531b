// Verification of the pointwise kernels against exact answers: consistency of the upwind fluxes,
// Roe's exact capture of a stationary normal shock (Rankine-Hugoniot), the slip wall's flux, the
// flux Jacobian against finite differences, rotation invariance, and the rounding to bfloat16. Exit status 0 when all pass.
#include <cmath>
#include <cstdio>

#include "bfloat16.hpp"
#include "boundary.hpp"

using namespace cfd;

static int failures = 0;

static void check(bool ok, const char* what, double value, double tolerance) {
    if (!ok) {
        std::printf("FAIL %s: %.3e (tolerance %.1e)\n", what, value, tolerance);
        failures++;
    } else {
        std::printf("ok   %s: %.3e\n", what, value);
    }
}

template <int D>
static double max_difference(const State<D>& a, const State<D>& b) {
    double m = 0.0;
    for (int i = 0; i < D + 2; i++) m = std::fmax(m, std::fabs(a[i] - b[i]));
    return m;
}

int main() {
    const Gas gas;
    const double g = gas.gamma;
    // consistency: F(w, w) = F(w) for both fluxes, any normal
    const State<3> w{1.2, 0.3, -0.4, 0.5, 0.9};
    const Vec<3> n{0.3, -0.7, 0.4};
    for (auto [name, flux] : {std::pair{"roe", &roe_flux<3>}, std::pair{"hllc", &hllc_flux<3>}}) {
        const double d = max_difference<3>(flux(w, w, n, gas, 0.1), euler_flux<3>(w, n, gas));
        char what[64];
        std::snprintf(what, sizeof what, "%s flux consistent", name);
        check(d < 1e-14, what, d, 1e-14);
    }
    // a stationary normal shock at M1 = 2 (Rankine-Hugoniot): Roe's flux is the exact flux
    {
        const double M1 = 2.0, rho1 = 1.0, p1 = 1.0 / g, u1 = M1;
        const double rho2 = rho1 * (g + 1) * M1 * M1 / ((g - 1) * M1 * M1 + 2);
        const double p2 = p1 * (1 + 2 * g / (g + 1) * (M1 * M1 - 1));
        const double u2 = rho1 * u1 / rho2;
        const State<2> left{rho1, u1, 0.0, p1}, right{rho2, u2, 0.0, p2};
        const Vec<2> x{1.0, 0.0};
        const double d = max_difference<2>(roe_flux<2>(left, right, x, gas, 0.0), euler_flux<2>(left, x, gas));
        check(d < 1e-13, "roe captures a stationary shock exactly", d, 1e-13);
        const double rh = max_difference<2>(euler_flux<2>(left, x, gas), euler_flux<2>(right, x, gas));
        check(rh < 1e-13, "the shock states satisfy Rankine-Hugoniot", rh, 1e-13);
    }
    // a stationary contact (same pressure, no normal velocity, different densities and tangential
    // velocities): both fluxes are exact, F = [0, p n, 0] (HLLC's star state is exercised: S_M = 0)
    {
        const State<2> left{1.0, 0.0, 0.3, 0.7}, right{0.25, 0.0, -0.5, 0.7};
        const Vec<2> x{2.0, 0.0};
        const State<2> exact{0.0, 0.7 * 2.0, 0.0, 0.0};
        for (auto [name, flux] : {std::pair{"roe", &roe_flux<2>}, std::pair{"hllc", &hllc_flux<2>}}) {
            const double d = max_difference<2>(flux(left, right, x, gas, 0.0), exact);
            char what[64];
            std::snprintf(what, sizeof what, "%s flux exact at a stationary contact", name);
            check(d < 1e-14, what, d, 1e-14);
        }
        // a moving contact (u = 0.4 both sides): HLLC is exact, F = F(left) = F(right)
        const State<2> l2{1.0, 0.4, 0.3, 0.7}, r2{0.25, 0.4, 0.3, 0.7};
        const double d = max_difference<2>(hllc_flux<2>(l2, r2, x, gas, 0.0), euler_flux<2>(l2, x, gas));
        check(d < 1e-14, "hllc flux exact at a moving contact", d, 1e-14);
        // Harten's fix changes only |lambda| < delta: at a strong jump in supersonic flow (all
        // eigenvalues far from 0) Roe with delta = 0.1 is the upwind flux F(left)
        const State<2> fast_l{1.0, 3.0, 0.0, 0.7}, fast_r{1.1, 3.05, 0.1, 0.8};
        const double u = max_difference<2>(roe_flux<2>(fast_l, fast_r, x, gas, 0.1), euler_flux<2>(fast_l, x, gas));
        check(u < 1e-13, "roe with the entropy fix is upwind at Mach 3", u, 1e-13);
    }
    // slip wall: no mass or energy through a fixed wall, the momentum flux is p n
    {
        const State<3> f = slip_wall_flux<3>(w, n, n, Vec<3>{}, gas);
        const double mass = std::fabs(f[0]) + std::fabs(f[4]);
        double momentum = 0.0;
        for (int k = 0; k < 3; k++) momentum = std::fmax(momentum, std::fabs(f[1 + k] - w[4] * n[k]));
        check(mass < 1e-15 && momentum < 1e-15, "fixed slip wall flux", std::fmax(mass, momentum), 1e-15);
        // a wall moving along its normal at v_n carries mass rho v_n |n| (transpiration)
        const Vec<3> v{0.1, 0.2, -0.3};
        const double vn = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
        const State<3> moving = slip_wall_flux<3>(w, n, n, v, gas);
        const double e = std::fabs(moving[0] - w[0] * vn);
        check(e < 1e-15, "moving wall mass flux rho v.n", e, 1e-15);
        // a wall turned by a small angle about z lets through the fixed face the mass flux that makes
        // the velocity tangent to the turned wall: rho (u . n_face) with u . n_wall = 0
        const double t = 0.01;
        const Vec<3> turned{n[0] - t * n[1], n[1] + t * n[0], n[2]};
        const State<3> through = slip_wall_flux<3>(w, n, turned, Vec<3>{}, gas);
        const double turned_area = std::sqrt(turned[0] * turned[0] + turned[1] * turned[1] + turned[2] * turned[2]);
        double un_wall = 0.0, un_face = 0.0;
        for (int k = 0; k < 3; k++) un_wall += w[1 + k] * turned[k] / turned_area;
        for (int k = 0; k < 3; k++) un_face += (w[1 + k] - un_wall * turned[k] / turned_area) * n[k];
        const double te = std::fabs(through[0] - w[0] * un_face);
        check(te < 1e-15 && std::fabs(through[0]) > 1e-4, "turned wall: mass through the face", te, 1e-15);
    }
    // the flux Jacobian against central differences of the flux
    {
        const State<3> q = conservative<3>(w, gas);
        const Block<3> A = flux_jacobian<3>(w, n, gas);
        double worst = 0.0;
        for (int c = 0; c < 5; c++) {
            State<3> qp = q, qm = q;
            const double h = 1e-6;
            qp[c] += h;
            qm[c] -= h;
            const State<3> fp = euler_flux<3>(primitive<3>(qp, gas), n, gas), fm = euler_flux<3>(primitive<3>(qm, gas), n, gas);
            for (int r = 0; r < 5; r++) worst = std::fmax(worst, std::fabs((fp[r] - fm[r]) / (2 * h) - A[r * 5 + c]));
        }
        check(worst < 1e-8, "flux Jacobian = finite differences", worst, 1e-8);
        // and the matrix-free product equals the matrix times the vector
        const State<3> dq{0.1, -0.2, 0.3, 0.05, -0.4};
        const State<3> product = flux_jacobian_times<3>(w, n, dq, gas);
        double gap = 0.0;
        for (int r = 0; r < 5; r++) {
            double row = 0.0;
            for (int c = 0; c < 5; c++) row += A[r * 5 + c] * dq[c];
            gap = std::fmax(gap, std::fabs(row - product[r]));
        }
        check(gap < 1e-14, "matrix-free Jacobian product = A dq", gap, 1e-14);
    }
    // rotation invariance: rotating the states and the normal rotates the flux (2D, 30 deg)
    {
        const double c = std::cos(0.5235987755982988), s = std::sin(0.5235987755982988);
        const State<2> a{1.0, 0.5, 0.1, 0.8}, b{0.8, 0.3, -0.2, 0.6};
        const Vec<2> nn{0.6, 0.8};
        auto rotate = [&](const State<2>& x) { return State<2>{x[0], c * x[1] - s * x[2], s * x[1] + c * x[2], x[3]}; };
        const Vec<2> rn{c * nn[0] - s * nn[1], s * nn[0] + c * nn[1]};
        for (auto [name, flux] : {std::pair{"roe", &roe_flux<2>}, std::pair{"hllc", &hllc_flux<2>}}) {
            const State<2> f = flux(a, b, nn, gas, 0.1), fr = flux(rotate(a), rotate(b), rn, gas, 0.1);
            const State<2> expected{f[0], c * f[1] - s * f[2], s * f[1] + c * f[2], f[3]};
            const double d = max_difference<2>(fr, expected);
            char what[64];
            std::snprintf(what, sizeof what, "%s flux rotation invariant", name);
            check(d < 1e-14, what, d, 1e-14);
        }
    }
    // bfloat16: exact where 8 bits of mantissa hold the value, ties to even, relative error <= 2^-8
    {
        const bool exact = to_bfloat16(1.0f) == 0x3F80 && to_bfloat16(-2.5f) == 0xC020 && from_bfloat16(0x3F80) == 1.0f;
        check(exact, "bfloat16 of 1 and -2.5 exact", exact ? 0.0 : 1.0, 0.0);
        const float tie_low = 1.0f + std::ldexp(1.0f, -8), tie_high = 1.0f + 3.0f * std::ldexp(1.0f, -8);
        const bool even = to_bfloat16(tie_low) == 0x3F80 && to_bfloat16(tie_high) == 0x3F82;
        check(even, "bfloat16 ties round to even", even ? 0.0 : 1.0, 0.0);
        double worst = 0.0;
        for (int k = 0; k < 20000; k++) {  // magnitudes 1e-30 .. 1e30, both signs
            const float x = (float)((k % 2 ? -1.0 : 1.0) * std::pow(10.0, -30.0 + 60.0 * k / 19999.0));
            worst = std::fmax(worst, std::fabs(from_bfloat16(to_bfloat16(x)) - x) / std::fabs(x));
        }
        check(worst <= std::ldexp(1.0, -8), "bfloat16 relative rounding error <= 2^-8", worst, std::ldexp(1.0, -8));
    }
    return failures == 0 ? 0 : 1;
}
