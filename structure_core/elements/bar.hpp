// bar.hpp: the prismatic two-node beam of NASTRAN's CBAR and CBAR-like CBEAM: axial, torsion and
// bending in two planes (Euler-Bernoulli, or Timoshenko when a shear factor is given), rigid end
// offsets and pin flags. Plane 1 (x-y) bends with I1, plane 2 (x-z) with I2.
//
// Mass per unit length m = rho A + nsm: lumped (m L / 2 on each end's three translations, and the
// polar inertia's half on each end's twist) or coupled (consistent: the cubic's in bending, the
// linear's in extension and twist). The polar inertia per unit length is CBEAM's rho (I1 + I2) + nsi;
// CBAR has none (MSC's CBAR carries no torsional inertia: pt145's torsion modes have the CMASS2s'
// generalized mass exactly).
#pragma once

#include <Eigen/Dense>

#include "line_element.hpp"

namespace aeroarma {

struct BarSection {
    double E, G;                 // moduli
    double A, I1, I2, J;         // area, bending inertias of planes 1 and 2, torsion constant
    double K1 = 0.0, K2 = 0.0;   // shear area factors of planes 1 and 2 (0: rigid in shear)
    double mass_per_length = 0.0;
    double polar_inertia_per_length = 0.0;
};

// Throws std::invalid_argument naming the value: a negative or non-finite constant, E <= 0, or a
// shear factor without a shear modulus.
void check_bar_section(const BarSection& s);

// K and M in the grids' basic DOFs (u1 u2 u3 r1 r2 r3 of grid A, then of grid B). v: the orientation
// vector (basic); offsets: from each grid to its end (basic); pins: bit d releases end DOF d
// (0-5 end A, 6-11 end B; element frame). Released DOFs carry no stiffness and no mass.
void bar_matrices(const Eigen::Vector3d& grid_a, const Eigen::Vector3d& grid_b, const Eigen::Vector3d& v,
                  const Eigen::Vector3d& offset_a, const Eigen::Vector3d& offset_b, const BarSection& section,
                  unsigned pins, bool coupled_mass, Matrix12& K, Matrix12& M);

}  // namespace aeroarma
