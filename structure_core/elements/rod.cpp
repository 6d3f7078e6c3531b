// rod.cpp: the rod's element matrices (rod.hpp), formed directly in basic components.
#include "rod.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace aeroarma {

void rod_matrices(const Eigen::Vector3d& grid_a, const Eigen::Vector3d& grid_b, double E, double G, double A,
                  double J, double mass_per_length, bool coupled_mass, Matrix12& K, Matrix12& M) {
    const double values[] = {E, G, A, J, mass_per_length};
    const char* names[] = {"E", "G", "A", "J", "mass per length"};
    for (int i = 0; i < 5; i++)
        if (!std::isfinite(values[i]) || values[i] < 0.0)
            throw std::invalid_argument(std::string(names[i]) + " = " + std::to_string(values[i]) + " (must be finite and >= 0)");
    const Eigen::Vector3d axis = grid_b - grid_a;
    const double L = axis.norm();
    if (!(L > 0.0)) throw std::invalid_argument("zero length (its grids coincide)");
    const Eigen::Matrix3d xx = axis * axis.transpose() / (L * L);  // projection on the axis
    Eigen::Matrix2d pair;
    pair << 1, -1, -1, 1;
    K.setZero();
    M.setZero();
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            K.block<3, 3>(6 * i, 6 * j) = pair(i, j) * E * A / L * xx;
            K.block<3, 3>(6 * i + 3, 6 * j + 3) = pair(i, j) * G * J / L * xx;
            const double share = coupled_mass ? (i == j ? 1.0 / 3.0 : 1.0 / 6.0) : (i == j ? 0.5 : 0.0);
            M.block<3, 3>(6 * i, 6 * j) = share * mass_per_length * L * Eigen::Matrix3d::Identity();
        }
}

}  // namespace aeroarma
