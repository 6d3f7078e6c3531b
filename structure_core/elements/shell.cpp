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

void check_section(const ShellSection& section, const Eigen::Vector3d& material_x, double theta, bool with_shear) {
    check_section_matrix<3>(section.membrane, "membrane");
    check_section_matrix<3>(section.bending, "bending");
    if (with_shear) check_section_matrix<2>(section.shear, "transverse shear");
    if (!std::isfinite(section.mass_per_area) || section.mass_per_area < 0.0)
        throw std::invalid_argument("mass per area " + std::to_string(section.mass_per_area) + " (must be finite and >= 0)");
    if (!std::isfinite(theta) || !material_x.allFinite()) throw std::invalid_argument("a non-finite material orientation");
}

// Rows: the element axes x (along `side` in the plane), y, z (along `normal`) in basic components.
Eigen::Matrix3d shell_axes(const Eigen::Vector3d& normal, const Eigen::Vector3d& side) {
    if (!(normal.norm() > 1e-12 * side.squaredNorm()) || !(side.norm() > 0.0))
        throw std::invalid_argument("degenerate shape (coincident or collinear corners, or zero area)");
    const Eigen::Vector3d ez = normal.normalized();
    const Eigen::Vector3d ex = (side - side.dot(ez) * ez).normalized();
    Eigen::Matrix3d axes;
    axes.row(0) = ex;
    axes.row(1) = ez.cross(ex);
    axes.row(2) = ez;
    return axes;
}

// The material axis 1's angle from the element's x: theta, or material_x projected (MCID).
double material_angle(const Eigen::Matrix3d& axes, const Eigen::Vector3d& material_x, double theta) {
    if (!(material_x.norm() > 0.0)) return theta;
    const Eigen::Vector3d ez = axes.row(2).transpose();
    const Eigen::Vector3d projected = material_x - material_x.dot(ez) * ez;
    if (!(projected.norm() > 1e-8 * material_x.norm()))
        throw std::invalid_argument("the material system's x axis is normal to the element");
    return std::atan2(projected.dot(axes.row(1)), projected.dot(axes.row(0)));
}

// Drilling: r3 at each of the C corners tied to the in-plane rotation (v,x - u,y) / 2 given by the
// corners' dN/dx, dN/dy there, each tie with stiffness penalty / C.
template <int C>
void add_drilling(Eigen::Matrix<double, 6 * C, 6 * C>& k, const double dx[C], const double dy[C], double penalty) {
    if (!(penalty > 0.0)) return;
    for (int c = 0; c < C; c++) {
        Eigen::Matrix<double, 6 * C, 1> b = Eigen::Matrix<double, 6 * C, 1>::Zero();
        b(6 * c + 5) = 1.0;
        for (int j = 0; j < C; j++) b(6 * j) += 0.5 * dy[j], b(6 * j + 1) -= 0.5 * dx[j];
        k += penalty / C * b * b.transpose();
    }
}

// K and M from the element's axes to the corners' basic DOFs.
template <int C>
void to_basic(const Eigen::Matrix3d& axes, const Eigen::Matrix<double, 6 * C, 6 * C>& k,
              const Eigen::Matrix<double, 6 * C, 6 * C>& m, Eigen::Matrix<double, 6 * C, 6 * C>& K,
              Eigen::Matrix<double, 6 * C, 6 * C>& M) {
    Eigen::Matrix<double, 6 * C, 6 * C> T = Eigen::Matrix<double, 6 * C, 6 * C>::Zero();
    for (int b = 0; b < 2 * C; b++) T.template block<3, 3>(3 * b, 3 * b) = axes;
    K = T.transpose() * k * T;
    M = T.transpose() * m * T;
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
    check_section(section, material_x, theta, true);
    const Eigen::Matrix3d axes = shell_axes((corners[2] - corners[0]).cross(corners[3] - corners[1]), corners[1] - corners[0]);
    const Eigen::Vector3d centre = 0.25 * (corners[0] + corners[1] + corners[2] + corners[3]);
    double xy[4][2];
    for (int i = 0; i < 4; i++) xy[i][0] = (corners[i] - centre).dot(axes.row(0)), xy[i][1] = (corners[i] - centre).dot(axes.row(1));
    const double angle = material_angle(axes, material_x, theta);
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
    double dx0[4], dy0[4];
    Eigen::Matrix2d J0 = Eigen::Matrix2d::Zero();
    for (int i = 0; i < 4; i++)
        for (int a = 0; a < 2; a++) J0(0, a) += 0.25 * corner_r[i] * xy[i][a], J0(1, a) += 0.25 * corner_s[i] * xy[i][a];
    const Eigen::Matrix2d J0inv = J0.inverse();
    for (int i = 0; i < 4; i++) {
        dx0[i] = J0inv(0, 0) * 0.25 * corner_r[i] + J0inv(0, 1) * 0.25 * corner_s[i];
        dy0[i] = J0inv(1, 0) * 0.25 * corner_r[i] + J0inv(1, 1) * 0.25 * corner_s[i];
    }
    add_drilling<4>(k, dx0, dy0, section.drilling * std::max(A(2, 2), 0.0) * area);

    for (const Mitc4Point& p : points)
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                const double value = section.mass_per_area * p.det * (coupled_mass ? p.N[i] * p.N[j] : (i == j ? p.N[i] : 0.0));
                for (int a = 0; a < 3; a++) m(6 * i + a, 6 * j + a) += value;
            }

    to_basic<4>(axes, k, m, K, M);
}

namespace {

// DKT (Batoz, Bathe and Ho 1980): the normal's rotations bx = Hx . U, by = Hy . U over the corners'
// U = (w, r1, r2) (r1 = w,y and r2 = -w,x at a corner), Kirchhoff's constraints held along the
// edges. Rows 0, 1: d/dxi and d/deta of Hx; rows 2, 3: of Hy, at area coordinates (L2, L3) = (xi, eta).
Eigen::Matrix<double, 4, 9> dkt_derivatives(const double xy[3][2], double xi, double eta) {
    const double L1 = 1 - xi - eta, L2 = xi, L3 = eta;
    // the six quadratic shape functions' derivatives (corners 1-3, then midpoints of 23, 31, 12)
    const double dN[2][6] = {{-(4 * L1 - 1), 4 * L2 - 1, 0.0, 4 * L3, -4 * L3, 4 * (L1 - L2)},
                             {-(4 * L1 - 1), 0.0, 4 * L3 - 1, 4 * L2, 4 * (L1 - L3), -4 * L2}};
    double a[3], b[3], c[3], d[3], e[3];  // of the sides 23, 31, 12 (k = 4, 5, 6)
    const int side[3][2] = {{1, 2}, {2, 0}, {0, 1}};
    for (int k = 0; k < 3; k++) {
        const double x = xy[side[k][0]][0] - xy[side[k][1]][0], y = xy[side[k][0]][1] - xy[side[k][1]][1];
        const double l2 = x * x + y * y;
        a[k] = -x / l2, b[k] = 0.75 * x * y / l2, c[k] = (0.25 * x * x - 0.5 * y * y) / l2;
        d[k] = -y / l2, e[k] = (0.25 * y * y - 0.5 * x * x) / l2;
    }
    Eigen::Matrix<double, 4, 9> H;
    for (int r = 0; r < 2; r++) {
        const double* n = dN[r];
        const double N4 = n[3], N5 = n[4], N6 = n[5];
        // corner i uses the two sides meeting at it: (6, 5) at 1, (4, 6) at 2, (5, 4) at 3
        const int next[3][2] = {{2, 1}, {0, 2}, {1, 0}};
        const double Nm[3] = {N4, N5, N6};
        for (int i = 0; i < 3; i++) {
            const int p = next[i][0], q = next[i][1];  // Hx_w = 1.5 (a_p N_p - a_q N_q)
            H(r, 3 * i) = 1.5 * (a[p] * Nm[p] - a[q] * Nm[q]);
            H(r, 3 * i + 1) = b[p] * Nm[p] + b[q] * Nm[q];
            H(r, 3 * i + 2) = n[i] - c[p] * Nm[p] - c[q] * Nm[q];
            H(2 + r, 3 * i) = 1.5 * (d[p] * Nm[p] - d[q] * Nm[q]);
            H(2 + r, 3 * i + 1) = -n[i] + e[p] * Nm[p] + e[q] * Nm[q];
            H(2 + r, 3 * i + 2) = -H(r, 3 * i + 1);
        }
    }
    return H;
}

}  // namespace

void tria3_matrices(const Eigen::Vector3d corners[3], const ShellSection& section, const Eigen::Vector3d& material_x,
                    double theta, bool coupled_mass, Matrix18& K, Matrix18& M) {
    check_section(section, material_x, theta, false);
    const Eigen::Vector3d normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
    const Eigen::Matrix3d axes = shell_axes(normal, corners[1] - corners[0]);
    double xy[3][2];
    for (int i = 0; i < 3; i++)
        xy[i][0] = (corners[i] - corners[0]).dot(axes.row(0)), xy[i][1] = (corners[i] - corners[0]).dot(axes.row(1));
    const double angle = material_angle(axes, material_x, theta);
    const Eigen::Matrix3d A = rotate_plane_stiffness(section.membrane, angle);
    const Eigen::Matrix3d D = rotate_plane_stiffness(section.bending, angle);
    const double area = 0.5 * normal.norm();
    Eigen::Matrix2d J;  // rows: d/dxi, d/deta of (x, y)
    J << xy[1][0] - xy[0][0], xy[1][1] - xy[0][1], xy[2][0] - xy[0][0], xy[2][1] - xy[0][1];
    const Eigen::Matrix2d Jinv = J.inverse();
    Matrix18 k = Matrix18::Zero(), m = Matrix18::Zero();

    // membrane: the constant-strain triangle; dN/dx of the linear shape functions
    double dx[3], dy[3];
    const double dxi[3] = {-1, 1, 0}, deta[3] = {-1, 0, 1};
    for (int i = 0; i < 3; i++) {
        dx[i] = Jinv(0, 0) * dxi[i] + Jinv(0, 1) * deta[i];
        dy[i] = Jinv(1, 0) * dxi[i] + Jinv(1, 1) * deta[i];
    }
    Eigen::Matrix<double, 3, 18> Bm = Eigen::Matrix<double, 3, 18>::Zero();
    for (int i = 0; i < 3; i++) {
        Bm(0, 6 * i) = dx[i];
        Bm(1, 6 * i + 1) = dy[i];
        Bm(2, 6 * i) = dy[i];
        Bm(2, 6 * i + 1) = dx[i];
    }
    k += Bm.transpose() * A * Bm * area;

    // bending: DKT with the 3-point midside rule (exact: the curvatures are linear)
    const double points[3][2] = {{0.5, 0.0}, {0.5, 0.5}, {0.0, 0.5}};
    const int dof[3] = {2, 3, 4};  // (w, r1, r2) of each corner
    for (const auto& pt : points) {
        const Eigen::Matrix<double, 4, 9> H = dkt_derivatives(xy, pt[0], pt[1]);
        Eigen::Matrix<double, 3, 9> Bb;
        const Eigen::Matrix<double, 1, 9> bx_x = Jinv(0, 0) * H.row(0) + Jinv(0, 1) * H.row(1);
        const Eigen::Matrix<double, 1, 9> bx_y = Jinv(1, 0) * H.row(0) + Jinv(1, 1) * H.row(1);
        const Eigen::Matrix<double, 1, 9> by_x = Jinv(0, 0) * H.row(2) + Jinv(0, 1) * H.row(3);
        const Eigen::Matrix<double, 1, 9> by_y = Jinv(1, 0) * H.row(2) + Jinv(1, 1) * H.row(3);
        Bb.row(0) = bx_x;
        Bb.row(1) = by_y;
        Bb.row(2) = bx_y + by_x;
        const Eigen::Matrix<double, 9, 9> kb = Bb.transpose() * D * Bb * (area / 3.0);
        for (int i = 0; i < 9; i++)
            for (int j = 0; j < 9; j++) k(6 * (i / 3) + dof[i % 3], 6 * (j / 3) + dof[j % 3]) += kb(i, j);
    }

    // drilling: r3 at each corner against the in-plane rotation (v,x - u,y) / 2 (constant here)
    add_drilling<3>(k, dx, dy, section.drilling * std::max(A(2, 2), 0.0) * area);

    const double mass = section.mass_per_area * area;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            const double share = coupled_mass ? (i == j ? 1.0 / 6.0 : 1.0 / 12.0) : (i == j ? 1.0 / 3.0 : 0.0);
            for (int a2 = 0; a2 < 3; a2++) m(6 * i + a2, 6 * j + a2) = share * mass;
        }

    to_basic<3>(axes, k, m, K, M);
}

}  // namespace aeroarma
