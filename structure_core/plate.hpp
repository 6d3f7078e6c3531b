// plate.hpp: the MITC4 Reissner-Mindlin plate element (Bathe & Dvorkin, 1985) for the modal analysis
// of wings modelled as flat plates of varying thickness.
//
// Degrees of freedom per node: w (transverse displacement), bx, by (rotations of the normal: the
// in-plane displacement through the thickness is u = z bx, v = z by). Curvatures
// k = [bx,x, by,y, bx,y + by,x], transverse shear g = [w,x + bx, w,y + by] (for a thin plate
// bx -> -w,x). Bending uses full 2x2 Gauss integration; the transverse shear is the MITC4 assumed
// covariant field tied at the mid-sides, which removes shear locking for thin plates. A flat plate of
// symmetric section has its membrane and bending problems uncoupled, so only bending is modelled.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <stdexcept>
#include <string>

namespace aeroarma {

// An orthotropic lamina: 1 is the fibre (grain) direction, 3 the plate normal.
struct PlateMaterial {
    double E1, E2, G12, G13, G23, nu12, density;
};

using Matrix12 = Eigen::Matrix<double, 12, 12>;

// Plane-stress stiffness [Q11 Q12 Q16; Q12 Q22 Q26; Q16 Q26 Q66] in x-y axes for fibres at angle
// `angle` (radians, from x towards y), and the transverse shear stiffness [[G_xz, G_xz,yz], [., G_yz]].
Eigen::Matrix3d plane_stress_stiffness(const PlateMaterial& m, double angle);
Eigen::Matrix2d transverse_shear_stiffness(const PlateMaterial& m, double angle);

// Throws std::invalid_argument naming the bad value: non-positive moduli or density, |nu12| too
// large for a positive definite material.
void check_material(const PlateMaterial& m);

// Element stiffness and consistent mass of one quadrilateral (nodes counter-clockwise, xy in
// metres), thickness at the nodes (bilinear in between), fibre angle in radians. Throws
// std::invalid_argument for a degenerate or clockwise element or a non-positive thickness at a Gauss
// point.
void mitc4_element(const double xy[4][2], const double thickness[4], const PlateMaterial& material,
                   double angle, Matrix12& K, Matrix12& M);

// One Gauss point of the element's 2 x 2 rule (weights 1): the curvatures [bx,x, by,y, bx,y + by,x]
// and the assumed transverse shear [g_x, g_y] over the 12 DOFs, the shape functions and their x, y
// derivatives, and det J. Shared with the NASTRAN shell (elements/shell.cpp). Throws
// std::invalid_argument for a degenerate or clockwise element.
struct Mitc4Point {
    Eigen::Matrix<double, 3, 12> bending;
    Eigen::Matrix<double, 2, 12> shear;
    double N[4], dx[4], dy[4];
    double det;
};
std::array<Mitc4Point, 4> mitc4_points(const double xy[4][2]);

}  // namespace aeroarma
