#include "plate.hpp"

#include <cmath>

namespace aeroarma {

namespace {

constexpr double shear_correction = 5.0 / 6.0;
const double node_r[4] = {-1, 1, 1, -1}, node_s[4] = {-1, -1, 1, 1};

void shape(double r, double s, double N[4], double dr[4], double ds[4]) {
    for (int i = 0; i < 4; i++) {
        N[i] = 0.25 * (1 + r * node_r[i]) * (1 + s * node_s[i]);
        dr[i] = 0.25 * node_r[i] * (1 + s * node_s[i]);
        ds[i] = 0.25 * node_s[i] * (1 + r * node_r[i]);
    }
}

// Jacobian rows: [x_r, y_r], [x_s, y_s]
Eigen::Matrix2d jacobian(const double xy[4][2], const double dr[4], const double ds[4]) {
    Eigen::Matrix2d J = Eigen::Matrix2d::Zero();
    for (int i = 0; i < 4; i++) {
        J(0, 0) += dr[i] * xy[i][0];
        J(0, 1) += dr[i] * xy[i][1];
        J(1, 0) += ds[i] * xy[i][0];
        J(1, 1) += ds[i] * xy[i][1];
    }
    return J;
}

// Covariant transverse shear along the parametric direction (tr, ts) at (r, s), as a row over the
// 12 DOFs: g_t = dw/dt + (dx/dt) bx + (dy/dt) by, with dt the derivative along (tr, ts).
Eigen::Matrix<double, 1, 12> covariant_shear(const double xy[4][2], double r, double s, double tr, double ts) {
    double N[4], dr[4], ds[4];
    shape(r, s, N, dr, ds);
    const Eigen::Matrix2d J = jacobian(xy, dr, ds);
    const double xt = tr * J(0, 0) + ts * J(1, 0), yt = tr * J(0, 1) + ts * J(1, 1);
    Eigen::Matrix<double, 1, 12> row;
    for (int i = 0; i < 4; i++) {
        row(3 * i) = tr * dr[i] + ts * ds[i];
        row(3 * i + 1) = xt * N[i];
        row(3 * i + 2) = yt * N[i];
    }
    return row;
}

}  // namespace

void check_material(const PlateMaterial& m) {
    const struct {
        const char* name;
        double value;
    } positive[] = {{"E1", m.E1}, {"E2", m.E2}, {"G12", m.G12}, {"G13", m.G13}, {"G23", m.G23},
                    {"density", m.density}};
    for (const auto& p : positive)
        if (!(p.value > 0.0) || !std::isfinite(p.value))
            throw std::invalid_argument(std::string("material ") + p.name + " = " + std::to_string(p.value) +
                                        " must be positive");
    const double nu21 = m.nu12 * m.E2 / m.E1;
    if (!std::isfinite(m.nu12) || !(m.nu12 * nu21 < 1.0))
        throw std::invalid_argument("material nu12 = " + std::to_string(m.nu12) +
                                    " makes the lamina stiffness indefinite (nu12 nu21 >= 1)");
}

Eigen::Matrix3d plane_stress_stiffness(const PlateMaterial& m, double angle) {
    const double nu21 = m.nu12 * m.E2 / m.E1, d = 1.0 - m.nu12 * nu21;
    const double Q11 = m.E1 / d, Q22 = m.E2 / d, Q12 = m.nu12 * m.E2 / d, Q66 = m.G12;
    const double c = std::cos(angle), s = std::sin(angle), c2 = c * c, s2 = s * s;
    Eigen::Matrix3d Q;
    Q(0, 0) = Q11 * c2 * c2 + 2 * (Q12 + 2 * Q66) * s2 * c2 + Q22 * s2 * s2;
    Q(1, 1) = Q11 * s2 * s2 + 2 * (Q12 + 2 * Q66) * s2 * c2 + Q22 * c2 * c2;
    Q(0, 1) = Q(1, 0) = (Q11 + Q22 - 4 * Q66) * s2 * c2 + Q12 * (s2 * s2 + c2 * c2);
    Q(0, 2) = Q(2, 0) = (Q11 - Q12 - 2 * Q66) * s * c2 * c + (Q12 - Q22 + 2 * Q66) * s2 * s * c;
    Q(1, 2) = Q(2, 1) = (Q11 - Q12 - 2 * Q66) * s2 * s * c + (Q12 - Q22 + 2 * Q66) * s * c2 * c;
    Q(2, 2) = (Q11 + Q22 - 2 * Q12 - 2 * Q66) * s2 * c2 + Q66 * (s2 * s2 + c2 * c2);
    return Q;
}

Eigen::Matrix2d transverse_shear_stiffness(const PlateMaterial& m, double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    Eigen::Matrix2d G;
    G(0, 0) = m.G13 * c * c + m.G23 * s * s;  // xz
    G(1, 1) = m.G13 * s * s + m.G23 * c * c;  // yz
    G(0, 1) = G(1, 0) = (m.G13 - m.G23) * c * s;
    return G;
}

std::array<Mitc4Point, 4> mitc4_points(const double xy[4][2]) {
    // MITC4 tying points: g_r at (0, -1) and (0, 1), g_s at (-1, 0) and (1, 0)
    const Eigen::Matrix<double, 1, 12> gr_a = covariant_shear(xy, 0, -1, 1, 0), gr_c = covariant_shear(xy, 0, 1, 1, 0);
    const Eigen::Matrix<double, 1, 12> gs_d = covariant_shear(xy, -1, 0, 0, 1), gs_b = covariant_shear(xy, 1, 0, 0, 1);
    const double g = 1.0 / std::sqrt(3.0);
    std::array<Mitc4Point, 4> points;
    for (int gp = 0; gp < 4; gp++) {
        Mitc4Point& p = points[gp];
        const double r = node_r[gp] * g, s = node_s[gp] * g;
        double dr[4], ds[4];
        shape(r, s, p.N, dr, ds);
        const Eigen::Matrix2d J = jacobian(xy, dr, ds);
        p.det = J.determinant();
        if (!(p.det > 0.0))
            throw std::invalid_argument("degenerate or clockwise element (Jacobian determinant " + std::to_string(p.det) +
                                        ")");
        const Eigen::Matrix2d Jinv = J.inverse();
        p.bending.setZero();
        for (int i = 0; i < 4; i++) {
            p.dx[i] = Jinv(0, 0) * dr[i] + Jinv(0, 1) * ds[i];
            p.dy[i] = Jinv(1, 0) * dr[i] + Jinv(1, 1) * ds[i];
            p.bending(0, 3 * i + 1) = p.dx[i];
            p.bending(1, 3 * i + 2) = p.dy[i];
            p.bending(2, 3 * i + 1) = p.dy[i];
            p.bending(2, 3 * i + 2) = p.dx[i];
        }
        // assumed covariant shear, then Cartesian: [g_r; g_s] = J [g_x; g_y]
        Eigen::Matrix<double, 2, 12> covariant;
        covariant.row(0) = 0.5 * (1 - s) * gr_a + 0.5 * (1 + s) * gr_c;
        covariant.row(1) = 0.5 * (1 - r) * gs_d + 0.5 * (1 + r) * gs_b;
        p.shear = Jinv * covariant;
    }
    return points;
}

void mitc4_element(const double xy[4][2], const double thickness[4], const PlateMaterial& material,
                   double angle, Matrix12& K, Matrix12& M) {
    const Eigen::Matrix3d Q = plane_stress_stiffness(material, angle);
    const Eigen::Matrix2d G = transverse_shear_stiffness(material, angle);
    K.setZero();
    M.setZero();
    for (const Mitc4Point& p : mitc4_points(xy)) {
        double h = 0.0;
        for (int i = 0; i < 4; i++) h += p.N[i] * thickness[i];
        if (!(h > 0.0)) throw std::invalid_argument("non-positive thickness " + std::to_string(h) + " in an element");
        Eigen::Matrix<double, 3, 12> Nm = Eigen::Matrix<double, 3, 12>::Zero();
        for (int i = 0; i < 4; i++)
            for (int k = 0; k < 3; k++) Nm(k, 3 * i + k) = p.N[i];
        const double weight = p.det;  // Gauss weights are 1
        K.noalias() += p.bending.transpose() * (h * h * h / 12.0 * Q) * p.bending * weight;
        K.noalias() += p.shear.transpose() * (shear_correction * h * G) * p.shear * weight;
        const Eigen::Vector3d inertia(material.density * h, material.density * h * h * h / 12.0,
                                      material.density * h * h * h / 12.0);
        M.noalias() += Nm.transpose() * inertia.asDiagonal() * Nm * weight;
    }
}

}  // namespace aeroarma
