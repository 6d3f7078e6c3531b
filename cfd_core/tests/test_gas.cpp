// gas.hpp: the conversions between conservative and primitive states, the Euler flux's Jacobian
// against differences of the flux, the matrix-free product against the matrix, the spectral radius.
#include "check.hpp"
#include "gas.hpp"

using namespace cfd;
using namespace cfd::test;

int main() {
    const Gas gas;
    const State<3> w{1.2, 0.3, -0.4, 0.5, 0.9};
    const Vec<3> n{0.3, -0.7, 0.4};
    {
        const State<3> back = primitive<3>(conservative<3>(w, gas), gas);
        check_below("primitive(conservative(w)) = w", max_difference(back, w, 5), 1e-15);
        check_below("speed of sound of p = 1/gamma, rho = 1 is 1", std::fabs(sound_speed<2>(State<2>{1.0, 0.0, 0.0, 1.0 / gas.gamma}, gas) - 1.0), 1e-15);
    }
    {  // a uniform stream's flux through n: mass rho u.n, momentum rho u u.n + p n, energy rho H u.n
        const State<3> f = euler_flux<3>(w, n, gas);
        const double un = w[1] * n[0] + w[2] * n[1] + w[3] * n[2];
        const double H = gas.gamma / (gas.gamma - 1.0) * w[4] / w[0] + 0.5 * (w[1] * w[1] + w[2] * w[2] + w[3] * w[3]);
        const State<3> exact{w[0] * un, w[0] * w[1] * un + w[4] * n[0], w[0] * w[2] * un + w[4] * n[1],
                             w[0] * w[3] * un + w[4] * n[2], w[0] * H * un};
        check_below("Euler flux", max_difference(f, exact, 5), 1e-15);
    }
    {  // the flux Jacobian against central differences of the flux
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
        check_below("flux Jacobian = finite differences", worst, 1e-8);
        // and the matrix-free product equals the matrix times the vector
        const State<3> dq{0.1, -0.2, 0.3, 0.05, -0.4};
        const State<3> product = flux_jacobian_times<3>(w, n, dq, gas);
        double gap = 0.0;
        for (int r = 0; r < 5; r++) {
            double row = 0.0;
            for (int c = 0; c < 5; c++) row += A[r * 5 + c] * dq[c];
            gap = std::fmax(gap, std::fabs(row - product[r]));
        }
        check_below("matrix-free Jacobian product = A dq", gap, 1e-14);
    }
    {  // the spectral radius is the largest eigenvalue of A(n) in magnitude: |u.n| + c |n|
        const double un = w[1] * n[0] + w[2] * n[1] + w[3] * n[2];
        const double expected = std::fabs(un) + sound_speed<3>(w, gas) * norm<3>(n);
        check_below("spectral radius |u.n| + c |n|", std::fabs(spectral_radius<3>(w, w, n, gas) - expected), 1e-15);
    }
    return summary();
}
