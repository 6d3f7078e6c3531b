// gas.hpp: the perfect gas and the Euler flux, pointwise and dimension-generic (D = 2 or 3).
//
// Conservative state q = [rho, rho u_1..u_D, rho E], primitive w = [rho, u_1..u_D, p],
// p = (gamma - 1) (rho E - rho |u|^2 / 2). Normals n are area-weighted (|n| = the face area).
#pragma once

#include <array>
#include <cmath>

namespace cfd {

template <int D>
using State = std::array<double, D + 2>;
template <int D>
using Vec = std::array<double, D>;
template <int D>
using Block = std::array<double, (D + 2) * (D + 2)>;  // row-major (D+2) x (D+2)

struct Gas {
    double gamma = 1.4;
};

template <int D>
inline double dot(const Vec<D>& a, const Vec<D>& b) {
    double s = 0.0;
    for (int k = 0; k < D; k++) s += a[k] * b[k];
    return s;
}

template <int D>
inline double norm(const Vec<D>& a) { return std::sqrt(dot<D>(a, a)); }

template <int D>
inline State<D> primitive(const State<D>& q, const Gas& gas) {
    State<D> w;
    w[0] = q[0];
    double kinetic = 0.0;
    for (int k = 0; k < D; k++) {
        w[1 + k] = q[1 + k] / q[0];
        kinetic += q[1 + k] * w[1 + k];
    }
    w[D + 1] = (gas.gamma - 1.0) * (q[D + 1] - 0.5 * kinetic);
    return w;
}

template <int D>
inline State<D> conservative(const State<D>& w, const Gas& gas) {
    State<D> q;
    q[0] = w[0];
    double kinetic = 0.0;
    for (int k = 0; k < D; k++) {
        q[1 + k] = w[0] * w[1 + k];
        kinetic += w[1 + k] * w[1 + k];
    }
    q[D + 1] = w[D + 1] / (gas.gamma - 1.0) + 0.5 * w[0] * kinetic;
    return q;
}

template <int D>
inline double sound_speed(const State<D>& w, const Gas& gas) { return std::sqrt(gas.gamma * w[D + 1] / w[0]); }

// |u.n| + c |n| at the average of the states a and b: the fastest wave through the face, times its area.
template <int D>
inline double spectral_radius(const State<D>& a, const State<D>& b, const Vec<D>& n, const Gas& gas) {
    double un = 0.0;
    for (int k = 0; k < D; k++) un += 0.5 * (a[1 + k] + b[1 + k]) * n[k];
    const double c = 0.5 * (sound_speed<D>(a, gas) + sound_speed<D>(b, gas));
    return std::fabs(un) + c * norm<D>(n);
}

// F(q) . n for the primitive state w, with the face moving at normal speed vn_face (0 for a fixed face).
template <int D>
inline State<D> euler_flux(const State<D>& w, const Vec<D>& n, const Gas& gas, double vn_face = 0.0) {
    double un = 0.0, kinetic = 0.0;
    for (int k = 0; k < D; k++) {
        un += w[1 + k] * n[k];
        kinetic += w[1 + k] * w[1 + k];
    }
    const double relative = un - vn_face;
    const double rho_h = gas.gamma / (gas.gamma - 1.0) * w[D + 1] + 0.5 * w[0] * kinetic;  // rho H
    State<D> f;
    f[0] = w[0] * relative;
    for (int k = 0; k < D; k++) f[1 + k] = w[0] * w[1 + k] * relative + w[D + 1] * n[k];
    f[D + 1] = rho_h * relative + w[D + 1] * vn_face;
    return f;
}

// dF.n/dq, the Euler flux Jacobian in conservative variables (for the implicit operator).
template <int D>
inline Block<D> flux_jacobian(const State<D>& w, const Vec<D>& n, const Gas& gas) {
    constexpr int V = D + 2;
    const double g1 = gas.gamma - 1.0;
    double un = 0.0, kinetic = 0.0;
    for (int k = 0; k < D; k++) {
        un += w[1 + k] * n[k];
        kinetic += w[1 + k] * w[1 + k];
    }
    const double phi = 0.5 * g1 * kinetic;
    const double H = gas.gamma / g1 * w[D + 1] / w[0] + 0.5 * kinetic;
    Block<D> A{};
    A[0 * V + 0] = 0.0;
    for (int k = 0; k < D; k++) A[0 * V + 1 + k] = n[k];
    A[0 * V + D + 1] = 0.0;
    for (int i = 0; i < D; i++) {
        const double ui = w[1 + i];
        A[(1 + i) * V + 0] = phi * n[i] - ui * un;
        for (int k = 0; k < D; k++) A[(1 + i) * V + 1 + k] = ui * n[k] - g1 * w[1 + k] * n[i] + (i == k ? un : 0.0);
        A[(1 + i) * V + D + 1] = g1 * n[i];
    }
    A[(D + 1) * V + 0] = un * (phi - H);
    for (int k = 0; k < D; k++) A[(D + 1) * V + 1 + k] = H * n[k] - g1 * w[1 + k] * un;
    A[(D + 1) * V + D + 1] = gas.gamma * un;
    return A;
}

// (dF.n/dq) dq without forming the Jacobian: the directional derivative of the flux.
template <int D>
inline State<D> flux_jacobian_times(const State<D>& w, const Vec<D>& n, const State<D>& dq, const Gas& gas) {
    const double g1 = gas.gamma - 1.0;
    double un = 0.0, kinetic = 0.0, u_dm = 0.0, dmn = 0.0;
    for (int k = 0; k < D; k++) {
        un += w[1 + k] * n[k];
        kinetic += w[1 + k] * w[1 + k];
        u_dm += w[1 + k] * dq[1 + k];
        dmn += dq[1 + k] * n[k];
    }
    const double H = gas.gamma / g1 * w[D + 1] / w[0] + 0.5 * kinetic;
    const double dp = g1 * (dq[D + 1] - u_dm + 0.5 * kinetic * dq[0]);
    const double rho_dun = dmn - un * dq[0];  // rho d(u.n)
    State<D> out;
    out[0] = dmn;
    for (int k = 0; k < D; k++) out[1 + k] = dq[1 + k] * un + w[1 + k] * rho_dun + dp * n[k];
    out[D + 1] = (dq[D + 1] + dp) * un + H * rho_dun;
    return out;
}

}  // namespace cfd
