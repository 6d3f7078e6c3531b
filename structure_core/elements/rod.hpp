// rod.hpp: NASTRAN's CROD and CONROD: extension (E A / L) and twist (G J / L) along the axis, no
// bending. Mass per unit length m = rho A + nsm on the three translations: lumped (m L / 2 on each
// end) or coupled (the linear's consistent mass, in every direction).
#pragma once

#include <Eigen/Dense>

#include "line_element.hpp"

namespace aeroarma {

// K and M in the grids' basic DOFs (as bar_matrices). Throws std::invalid_argument for a zero
// length or a negative or non-finite constant.
void rod_matrices(const Eigen::Vector3d& grid_a, const Eigen::Vector3d& grid_b, double E, double G, double A,
                  double J, double mass_per_length, bool coupled_mass, Matrix12& K, Matrix12& M);

}  // namespace aeroarma
