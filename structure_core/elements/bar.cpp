// bar.cpp: the beam's element matrices (bar.hpp) in its own frame, then carried to the grids.
#include "bar.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace aeroarma {

namespace {

// Bending in one plane: DOFs (deflection, rotation) at A then B, with the rotation the deflection's
// slope (plane 1: u2 and r3). phi = 12 E I / (k A G L^2) is the shear flexibility (Timoshenko).
Eigen::Matrix4d bending_stiffness(double EI, double L, double phi) {
    Eigen::Matrix4d k;
    const double L2 = L * L;
    k << 12, 6 * L, -12, 6 * L,
         6 * L, (4 + phi) * L2, -6 * L, (2 - phi) * L2,
         -12, -6 * L, 12, -6 * L,
         6 * L, (2 - phi) * L2, -6 * L, (4 + phi) * L2;
    return EI / ((1 + phi) * L2 * L) * k;
}

Eigen::Matrix4d bending_mass(double m, double L) {  // the cubic's consistent mass
    Eigen::Matrix4d k;
    const double L2 = L * L;
    k << 156, 22 * L, 54, -13 * L,
         22 * L, 4 * L2, 13 * L, -3 * L2,
         54, 13 * L, 156, -22 * L,
         -13 * L, -3 * L2, -22 * L, 4 * L2;
    return m * L / 420.0 * k;
}

// Adds a 4 x 4 plane block at DOFs d (sign: -1 flips the rotation, plane 2's r2 = -du3/dx)
void add_plane(Matrix12& target, const Eigen::Matrix4d& block, const int d[4], double sign) {
    const double s[4] = {1.0, sign, 1.0, sign};
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) target(d[i], d[j]) += s[i] * s[j] * block(i, j);
}

void add_pair(Matrix12& target, int a, int b, double diagonal, double off_diagonal) {
    target(a, a) += diagonal;
    target(b, b) += diagonal;
    target(a, b) += off_diagonal;
    target(b, a) += off_diagonal;
}

double shear_flexibility(double EI, double k, const BarSection& s, double L) {
    return k > 0.0 && EI > 0.0 ? 12.0 * EI / (k * s.A * s.G * L * L) : 0.0;
}

}  // namespace

void check_bar_section(const BarSection& s) {
    const double values[] = {s.E, s.G, s.A, s.I1, s.I2, s.J, s.K1, s.K2, s.mass_per_length, s.polar_inertia_per_length};
    const char* names[] = {"E", "G", "A", "I1", "I2", "J", "K1", "K2", "mass per length", "polar inertia per length"};
    for (int i = 0; i < 10; i++)
        if (!std::isfinite(values[i]) || values[i] < 0.0)
            throw std::invalid_argument(std::string(names[i]) + " = " + std::to_string(values[i]) + " (must be finite and >= 0)");
    if (!(s.E > 0.0)) throw std::invalid_argument("E = " + std::to_string(s.E) + " (must be > 0)");
    if ((s.K1 > 0.0 || s.K2 > 0.0) && !(s.G > 0.0 && s.A > 0.0))
        throw std::invalid_argument("a shear factor K1/K2 with G = 0 or A = 0 (shear flexibility needs both)");
}

void bar_matrices(const Eigen::Vector3d& grid_a, const Eigen::Vector3d& grid_b, const Eigen::Vector3d& v,
                  const Eigen::Vector3d& offset_a, const Eigen::Vector3d& offset_b, const BarSection& s,
                  unsigned pins, bool coupled_mass, Matrix12& K, Matrix12& M) {
    check_bar_section(s);
    const Eigen::Vector3d end_a = grid_a + offset_a, end_b = grid_b + offset_b;
    const Eigen::Matrix3d axes = element_axes(end_a, end_b, v);
    const double L = (end_b - end_a).norm();

    Matrix12 k = Matrix12::Zero(), m = Matrix12::Zero();
    add_pair(k, 0, 6, s.E * s.A / L, -s.E * s.A / L);
    add_pair(k, 3, 9, s.G * s.J / L, -s.G * s.J / L);
    const int plane1[4] = {1, 5, 7, 11}, plane2[4] = {2, 4, 8, 10};
    add_plane(k, bending_stiffness(s.E * s.I1, L, shear_flexibility(s.E * s.I1, s.K1, s, L)), plane1, 1.0);
    add_plane(k, bending_stiffness(s.E * s.I2, L, shear_flexibility(s.E * s.I2, s.K2, s, L)), plane2, -1.0);

    const double mass = s.mass_per_length * L, polar = s.polar_inertia_per_length * L;
    if (coupled_mass) {
        add_pair(m, 0, 6, mass / 3.0, mass / 6.0);
        add_pair(m, 3, 9, polar / 3.0, polar / 6.0);
        add_plane(m, bending_mass(s.mass_per_length, L), plane1, 1.0);
        add_plane(m, bending_mass(s.mass_per_length, L), plane2, -1.0);
    } else {
        for (int d : {0, 1, 2, 6, 7, 8}) m(d, d) = mass / 2.0;
        m(3, 3) = m(9, 9) = polar / 2.0;
    }
    if (pins) {
        release_dofs(k, pins);
        for (int d = 0; d < 12; d++)
            if (pins & (1u << d)) m.row(d).setZero(), m.col(d).setZero();
    }
    const Matrix12 T = end_transform(axes, offset_a, offset_b);
    K = T.transpose() * k * T;
    M = T.transpose() * m * T;
}

}  // namespace aeroarma
