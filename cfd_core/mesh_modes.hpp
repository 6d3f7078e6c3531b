// mesh_modes.hpp: the volume mesh's motion with the structure's modes. Each mode's displacement of
// every node is interpolated once from the wall's by inverse-distance weighting (Witteveen & Bijl,
// "Explicit mesh deformation using inverse distance weighting interpolation", AIAA 2009-3996): the
// wall's nodes move with the mode, the far field's do not, a symmetry plane's nodes slide in it, and
// every other node takes the weighted mean of the wall's and the far field's displacements with the
// weights A_s ((L / r)^3 + (alpha L / r)^5), A_s the source's boundary area, r its distance, L the
// wall's size and alpha = 0.2 (the fifth power keeps the mesh near the wall moving with it, the third
// spreads the rest). The weights do not depend on the motion, so the mesh at q is x0 + sum q_k d_k
// exactly: the unit's state needs no mesh.
//
// The amplitude limit of a mode is the largest |q_k| (of either sign) that keeps every element of the
// mesh's orientation, from the exact roots of each element's measure, a polynomial of degree dim in
// q_k.
#pragma once

#include <string>
#include <vector>

#include "dual_geometry.hpp"

namespace cfd {

struct MeshModes {
    int dim = 2, modes = 0;
    long nodes = 0;
    std::vector<double> x0;  // the mesh at rest, nodes x dim
    std::vector<double> d;   // per node, mode and axis: the displacement per unit q
    // x0 + sum_k q_k d_k
    void positions(const double* q, std::vector<double>& x) const;
};

// How a boundary tag's nodes move: with the modes (a wall), not at all (the far field), in their
// plane (a symmetry plane).
enum class TagMotion { moves, fixed, slides };

// wall_displacement: per boundary entry, mode and axis (the entries of moving tags are read).
// Throws std::invalid_argument if no tag moves.
MeshModes interpolate_mesh_modes(const DualMesh& mesh, const std::vector<TagMotion>& tag_motion, int modes,
                                 const double* wall_displacement);

// Per mode, the amplitude limit (1e12, "none", for a mode that cannot invert an element).
std::vector<double> amplitude_limits(const DualTopology& topology, const MeshModes& modes);

}  // namespace cfd
