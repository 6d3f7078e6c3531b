// point_mass.cpp: the rigid body's mass matrix (point_mass.hpp).
#include "point_mass.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace aeroarma {

Matrix6 point_mass_matrix(double m, const Eigen::Vector3d& r, const Eigen::Matrix3d& inertia) {
    if (!std::isfinite(m) || m < 0.0) throw std::invalid_argument("mass " + std::to_string(m) + " (must be finite and >= 0)");
    if (!r.allFinite() || !inertia.allFinite()) throw std::invalid_argument("a non-finite offset or inertia");
    const double scale = std::max(inertia.cwiseAbs().maxCoeff(), 1e-300);
    if ((inertia - inertia.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale)
        throw std::invalid_argument("an inertia matrix that is not symmetric");
    if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia).eigenvalues().minCoeff() < -1e-12 * scale)
        throw std::invalid_argument("an inertia matrix that is not positive semi-definite");
    Eigen::Matrix3d S;
    S << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    Matrix6 M;
    M.block<3, 3>(0, 0) = m * Eigen::Matrix3d::Identity();
    M.block<3, 3>(0, 3) = -m * S;
    M.block<3, 3>(3, 0) = m * S;  // (-m S)^T, S being skew
    M.block<3, 3>(3, 3) = m * S.transpose() * S + inertia;
    return M;
}

}  // namespace aeroarma
