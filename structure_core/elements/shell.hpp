// shell.hpp: NASTRAN's CQUAD4 and CTRIA3 as flat shells: membrane, bending and transverse shear of a PSHELL
// section (its A, D and S matrices, through-thickness integrals of MID1, MID2 and MID3), on the
// element's mean plane.
//
// - Membrane: the bilinear quadrilateral with Wilson's incompatible modes and Taylor's correction
//   (QM6: passes the patch test and does not lock in in-plane bending), condensed.
// - Bending and transverse shear: the MITC4 plate (plate.hpp's assumed covariant shear: no shear
//   locking when thin).
// - Drilling: the normal rotation at each corner tied to the element's in-plane rotation at its
//   centre, (v,x - u,y)/2, with a stiffness `drilling` x A66 x area (NASTRAN's K6ROT role: it
//   removes the singular DOF of flat shells and does not resist any rigid motion).
// - Mass: mass per area on the translations, lumped (int N_i dA at each corner, NASTRAN's default)
//   or coupled (int N_i N_j dA); no rotary inertia.
//
// CTRIA3: the constant-strain membrane, the discrete Kirchhoff triangle in bending (DKT: Batoz,
// Bathe and Ho, IJNME 15, 1980; thin plates: no transverse shear flexibility, MID3 is not used), the
// same drilling tie, and mass lumped (a third at each corner) or coupled (the linear triangle's);
// its frame has x along G1G2.
//
// The element frame: z along the diagonals' cross product (G1G3 x G2G4), x along G1G2 projected on
// the plane, y = z x x; the corners are projected on the plane through their centroid. The material
// axes are at angle `theta` from x about z (NASTRAN's THETA, from the G1-G2 side), or along the
// projection of `material_x` when it is not zero (NASTRAN's MCID).
#pragma once

#include <Eigen/Dense>

namespace aeroarma {

using Matrix24 = Eigen::Matrix<double, 24, 24>;

struct ShellSection {
    Eigen::Matrix3d membrane;  // A: membrane force per strain [u,x v,y u,y+v,x], material axes
    Eigen::Matrix3d bending;   // D: moment per curvature, material axes
    Eigen::Matrix2d shear;     // S: transverse shear force per shear strain [g_xz g_yz], material axes
    double mass_per_area = 0.0;
    double drilling = 1e-4;
};

// The membrane, bending or shear stiffness of the material axes in the element's: Q_e = T^T Q T
// (engineering strains) for the material axis 1 at `angle` from the element's x.
Eigen::Matrix3d rotate_plane_stiffness(const Eigen::Matrix3d& Q, double angle);
Eigen::Matrix2d rotate_shear_stiffness(const Eigen::Matrix2d& S, double angle);

// K and M over the corners' basic DOFs (u1 u2 u3 r1 r2 r3 of G1, ..., G4). Throws
// std::invalid_argument for coincident corners, a concave or degenerate shape, a section matrix
// that is not symmetric positive semi-definite, or a non-finite value.
void quad4_matrices(const Eigen::Vector3d corners[4], const ShellSection& section, const Eigen::Vector3d& material_x,
                    double theta, bool coupled_mass, Matrix24& K, Matrix24& M);

using Matrix18 = Eigen::Matrix<double, 18, 18>;

// As quad4_matrices for a triangle's corners G1..G3 (theta from the G1-G2 side); the shear section
// is not used (Kirchhoff).
void tria3_matrices(const Eigen::Vector3d corners[3], const ShellSection& section, const Eigen::Vector3d& material_x,
                    double theta, bool coupled_mass, Matrix18& K, Matrix18& M);

}  // namespace aeroarma
