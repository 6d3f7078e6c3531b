// shell.cpp: the flat CQUAD4 shell (shell.hpp).
#include "shell.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "plate.hpp"

namespace aeroarma {

namespace {

const double corner_r[4] = {-1, 1, 1, -1}, corner_s[4] = {-1, -1, 1, 1};

template <int N>
void check_section_matrix(const Eigen::Matrix<double, N, N>& Q, const char* name) {
    if (!Q.allFinite()) throw std::invalid_argument(std::string("a non-finite ") + name + " stiffness");
    const double scale = std::max(Q.cwiseAbs().maxCoeff(), 1e-300);
    if ((Q - Q.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale)
        throw std::invalid_argument(std::string("a ") + name + " stiffness that is not symmetric");
    if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>>(Q).eigenvalues().minCoeff() < -1e-12 * scale)
        throw std::invalid_argument(std::string("a ") + name + " stiffness that is not positive semi-definite");
}

// The membrane's stiffness over (u_i, v_i) of the corners, QM6's incompatible modes condensed.
Eigen::Matrix<double, 8, 8> membrane_stiffness(const std::array<Mitc4Point, 4>& points, const double xy[4][2],
                                               const Eigen::Matrix3d& A) {
    Eigen::Matrix2d J0 = Eigen::Matrix2d::Zero();  // at the centre: rows [x_r, y_r], [x_s, y_s]
    for (int i = 0; i < 4; i++)
        for (int a = 0; a < 2; a++) J0(0, a) += 0.25 * corner_r[i] * xy[i][a], J0(1, a) += 0.25 * corner_s[i] * xy[i][a];
    const Eigen::Matrix2d J0inv = J0.inverse();
    const double det0 = J0.determinant();
    const double g = 1.0 / std::sqrt(3.0);
    Eigen::Matrix<double, 8, 8> Kcc = Eigen::Matrix<double, 8, 8>::Zero();
    Eigen::Matrix<double, 8, 4> Kci = Eigen::Matrix<double, 8, 4>::Zero();
    Eigen::Matrix4d Kii = Eigen::Matrix4d::Zero();
    for (int gp = 0; gp < 4; gp++) {
        const Mitc4Point& p = points[gp];
        Eigen::Matrix<double, 3, 8> Bc = Eigen::Matrix<double, 3, 8>::Zero();
        for (int i = 0; i < 4; i++) {
            Bc(0, 2 * i) = p.dx[i];
            Bc(1, 2 * i + 1) = p.dy[i];
            Bc(2, 2 * i) = p.dy[i];
            Bc(2, 2 * i + 1) = p.dx[i];
        }
        // P1 = 1 - r^2, P2 = 1 - s^2 with the centre's Jacobian and det0 / det (Taylor's correction)
        const double r = corner_r[gp] * g, s = corner_s[gp] * g;
        const Eigen::Vector2d d1 = J0inv * Eigen::Vector2d(-2 * r, 0.0), d2 = J0inv * Eigen::Vector2d(0.0, -2 * s);
        Eigen::Matrix<double, 3, 4> Bi;
        Bi << d1.x(), d2.x(), 0, 0,
              0, 0, d1.y(), d2.y(),
              d1.y(), d2.y(), d1.x(), d2.x();
        Bi *= det0 / p.det;
        Kcc += Bc.transpose() * A * Bc * p.det;
        Kci += Bc.transpose() * A * Bi * p.det;
        Kii += Bi.transpose() * A * Bi * p.det;
    }
    if (std::fabs(Kii.determinant()) <= 1e-300) return Kcc;  // no membrane stiffness (A = 0)
    return Kcc - Kci * Kii.ldlt().solve(Kci.transpose());
}

}  // namespace

Eigen::Matrix3d rotate_plane_stiffness(const Eigen::Matrix3d& Q, double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    Eigen::Matrix3d T;  // element strains -> material strains
    T << c * c, s * s, c * s,
         s * s, c * c, -c * s,
         -2 * c * s, 2 * c * s, c * c - s * s;
    return T.transpose() * Q * T;
}

Eigen::Matrix2d rotate_shear_stiffness(const Eigen::Matrix2d& S, double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    Eigen::Matrix2d R;
    R << c, s, -s, c;
    return R.transpose() * S * R;
}

void quad4_matrices(const Eigen::Vector3d corners[4], const ShellSection& section, const Eigen::Vector3d& material_x,
                    double theta, bool coupled_mass, Matrix24& K, Matrix24& M) {
    check_section_matrix<3>(section.membrane, "membrane");
    check_section_matrix<3>(section.bending, "bending");
    check_section_matrix<2>(section.shear, "transverse shear");
    if (!std::isfinite(section.mass_per_area) || section.mass_per_area < 0.0)
        throw std::invalid_argument("mass per area " + std::to_string(section.mass_per_area) + " (must be finite and >= 0)");
    if (!std::isfinite(theta) || !material_x.allFinite()) throw std::invalid_argument("a non-finite material orientation");
    const Eigen::Vector3d normal = (corners[2] - corners[0]).cross(corners[3] - corners[1]);
    const Eigen::Vector3d side = corners[1] - corners[0];
    if (!(normal.norm() > 1e-12 * side.squaredNorm()) || !(side.norm() > 0.0))
        throw std::invalid_argument("degenerate shape (coincident corners or zero area)");
    const Eigen::Vector3d ez = normal.normalized();
    const Eigen::Vector3d ex = (side - side.dot(ez) * ez).normalized(), ey = ez.cross(ex);
    const Eigen::Vector3d centre = 0.25 * (corners[0] + corners[1] + corners[2] + corners[3]);
    double xy[4][2];
    for (int i = 0; i < 4; i++) xy[i][0] = (corners[i] - centre).dot(ex), xy[i][1] = (corners[i] - centre).dot(ey);
    double angle = theta;
    if (material_x.norm() > 0.0) {
        const Eigen::Vector3d projected = material_x - material_x.dot(ez) * ez;
        if (!(projected.norm() > 1e-8 * material_x.norm()))
            throw std::invalid_argument("the material system's x axis is normal to the element");
        angle = std::atan2(projected.dot(ey), projected.dot(ex));
    }
    const Eigen::Matrix3d A = rotate_plane_stiffness(section.membrane, angle);
    const Eigen::Matrix3d D = rotate_plane_stiffness(section.bending, angle);
    const Eigen::Matrix2d S = rotate_shear_stiffness(section.shear, angle);
    const std::array<Mitc4Point, 4> points = mitc4_points(xy);  // throws for a concave shape

    Matrix24 k = Matrix24::Zero(), m = Matrix24::Zero();
    const Eigen::Matrix<double, 8, 8> Km = membrane_stiffness(points, xy, A);
    for (int i = 0; i < 8; i++)
        for (int j = 0; j < 8; j++) k(6 * (i / 2) + i % 2, 6 * (j / 2) + j % 2) += Km(i, j);
    // MITC4's (w, bx, by) are (u3, r2, -r1): bx = r2 moves u1 = z bx, by = -r1 moves u2 = z by
    const int plate_dof[3] = {2, 4, 3};
    const double plate_sign[3] = {1.0, 1.0, -1.0};
    Matrix12 Kb = Matrix12::Zero();
    double area = 0.0;
    for (const Mitc4Point& p : points) {
        Kb += p.bending.transpose() * D * p.bending * p.det + p.shear.transpose() * S * p.shear * p.det;
        area += p.det;
    }
    for (int i = 0; i < 12; i++)
        for (int j = 0; j < 12; j++)
            k(6 * (i / 3) + plate_dof[i % 3], 6 * (j / 3) + plate_dof[j % 3]) += plate_sign[i % 3] * plate_sign[j % 3] * Kb(i, j);

    // drilling: r3 at each corner against the centre's in-plane rotation (v,x - u,y) / 2
    const double penalty = section.drilling * std::max(A(2, 2), 0.0) * area;
    if (penalty > 0.0) {
        double dx0[4], dy0[4];
        Eigen::Matrix2d J0 = Eigen::Matrix2d::Zero();
        for (int i = 0; i < 4; i++)
            for (int a = 0; a < 2; a++) J0(0, a) += 0.25 * corner_r[i] * xy[i][a], J0(1, a) += 0.25 * corner_s[i] * xy[i][a];
        const Eigen::Matrix2d J0inv = J0.inverse();
        for (int i = 0; i < 4; i++) {
            dx0[i] = J0inv(0, 0) * 0.25 * corner_r[i] + J0inv(0, 1) * 0.25 * corner_s[i];
            dy0[i] = J0inv(1, 0) * 0.25 * corner_r[i] + J0inv(1, 1) * 0.25 * corner_s[i];
        }
        for (int c = 0; c < 4; c++) {
            Eigen::Matrix<double, 24, 1> b = Eigen::Matrix<double, 24, 1>::Zero();
            b(6 * c + 5) = 1.0;
            for (int j = 0; j < 4; j++) b(6 * j) += 0.5 * dy0[j], b(6 * j + 1) -= 0.5 * dx0[j];
            k += 0.25 * penalty * b * b.transpose();
        }
    }

    for (const Mitc4Point& p : points)
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                const double value = section.mass_per_area * p.det * (coupled_mass ? p.N[i] * p.N[j] : (i == j ? p.N[i] : 0.0));
                for (int a = 0; a < 3; a++) m(6 * i + a, 6 * j + a) += value;
            }

    Matrix24 T = Matrix24::Zero();
    Eigen::Matrix3d axes;
    axes.row(0) = ex;
    axes.row(1) = ey;
    axes.row(2) = ez;
    for (int b = 0; b < 8; b++) T.block<3, 3>(3 * b, 3 * b) = axes;
    K = T.transpose() * k * T;
    M = T.transpose() * m * T;
}

}  // namespace aeroarma
