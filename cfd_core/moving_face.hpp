// moving_face.hpp: the flux through a dual face that moves with the mesh (arbitrary Lagrangian-
// Eulerian). The face's normal speed s (area-weighted, s = v . n: the volume it sweeps per unit time,
// from the geometric conservation law) gives it the velocity v = s n / |n|^2. Any flux of the mesh at
// rest (a Riemann solver, a boundary condition) then serves the moving face: the states are seen from
// the face (velocities less v), and the flux found there is carried back, F = F' + (0, v F'_rho,
// v . F'_m + |v|^2 / 2 F'_rho). For the Euler flux this is exactly F . n - s q (Galilean invariance),
// and an upwind solver's dissipation is its own with the waves at u . n - s, as an ALE scheme's.
#pragma once

#include "gas.hpp"

namespace cfd {

template <int D>
Vec<D> face_velocity(const Vec<D>& n, double speed) {
    double area2 = 0.0;
    for (int k = 0; k < D; k++) area2 += n[k] * n[k];
    Vec<D> v;
    for (int k = 0; k < D; k++) v[k] = speed * n[k] / area2;
    return v;
}

// the primitive state w seen from a face moving with velocity v
template <int D>
State<D> seen_from_face(State<D> w, const Vec<D>& v) {
    for (int k = 0; k < D; k++) w[1 + k] -= v[k];
    return w;
}

// the flux f found in the face's frame, in the mesh's
template <int D>
State<D> to_mesh_frame(State<D> f, const Vec<D>& v) {
    double momentum = 0.0, speed2 = 0.0;
    for (int k = 0; k < D; k++) momentum += v[k] * f[1 + k], speed2 += v[k] * v[k];
    f[D + 1] += momentum + 0.5 * speed2 * f[0];
    for (int k = 0; k < D; k++) f[1 + k] += v[k] * f[0];
    return f;
}

}  // namespace cfd
