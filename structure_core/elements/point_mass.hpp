// point_mass.hpp: a rigid body attached to a grid (NASTRAN's CONM2): mass m at the offset r from
// the grid, inertia I about its own centre of gravity (basic components). Its velocity is
// v - r x omega, so KE = 1/2 m |v - S omega|^2 + 1/2 omega^T I omega with S = [r]x.
#pragma once

#include <Eigen/Dense>

namespace aeroarma {

using Matrix6 = Eigen::Matrix<double, 6, 6>;

// The 6 x 6 mass in the grid's basic DOFs; throws std::invalid_argument for m < 0, a non-finite
// value or an inertia that is not symmetric positive semi-definite.
Matrix6 point_mass_matrix(double m, const Eigen::Vector3d& r, const Eigen::Matrix3d& inertia);

}  // namespace aeroarma
