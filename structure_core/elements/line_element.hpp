// line_element.hpp: what the two-node elements (bar, rod) share: the element frame and the carrying
// of a 12 x 12 element matrix from the element's end DOFs to its grids' basic DOFs.
//
// DOF order at each end: u1 u2 u3 r1 r2 r3, end A then end B (12 in all). The element frame's x runs
// from end A to end B; y lies in the plane of x and the orientation vector v (NASTRAN's plane 1);
// z = x cross y (plane 2 is x-z).
#pragma once

#include <Eigen/Dense>

namespace aeroarma {

using Matrix12 = Eigen::Matrix<double, 12, 12>;

// Rows: the element axes x, y, z in basic components (u_element = Lambda u_basic). Throws
// std::invalid_argument for a zero length or v parallel to the axis.
Eigen::Matrix3d element_axes(const Eigen::Vector3d& end_a, const Eigen::Vector3d& end_b, const Eigen::Vector3d& v);

// T such that the element's end DOFs (element frame) are T times its grids' DOFs (basic): the
// rotation Lambda at each end after the rigid offset (u_end = u_grid + r_grid x w, w the offset
// from the grid to the end, in basic). K_basic = T^T K_element T.
Matrix12 end_transform(const Eigen::Matrix3d& axes, const Eigen::Vector3d& offset_a, const Eigen::Vector3d& offset_b);

// Releases the DOFs `pins` (NASTRAN pin flags: a set of the digits 1-6 per end, as bit masks over
// the 12 end DOFs) by static condensation: the element then carries no force in them.
void release_dofs(Matrix12& K, unsigned pins);

}  // namespace aeroarma
