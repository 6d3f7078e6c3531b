// dual_mesh.hpp: the median-dual control volumes of a mesh of triangles or quadrilaterals in 2D,
// tetrahedra in 3D, as the edge-based scheme needs them: per edge (i, j) the dual-face normal n_ij (area-weighted,
// from i to j), per node the dual volume, per boundary node and boundary tag the summed boundary
// normal (outward). For every node, sum_j n_ij + sum of its boundary normals = 0: the dual cells
// close, which is what preserves a uniform stream to round-off.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace cfd {

struct BoundaryNode {
    long node;
    int tag;
    std::array<double, 3> normal;  // outward, area-weighted (third component 0 in 2D)
};

struct DualMesh {
    int dim = 2;
    int element_nodes = 3;               // of the elements it was built from: dim + 1, or 4 (quadrilaterals)
    long n_nodes = 0;
    std::vector<double> x;               // n_nodes x dim
    std::vector<long> edges;             // n_edges x 2, i < j
    std::vector<double> edge_normal;     // n_edges x dim
    std::vector<double> volume;          // n_nodes
    std::vector<BoundaryNode> boundary;  // one per (node, tag)
    long n_edges() const { return (long)edges.size() / 2; }
};

struct MeshError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// elements: n_elements x element_nodes node indices (0: dim + 1, simplices; 4 in 2D: quadrilaterals,
// their nodes in order round the cell, a triangle among them as a quadrilateral with its last node
// repeated); faces: n_faces x dim node indices with one tag each. A quadrilateral's dual faces join its
// sides' midpoints to the mean of its nodes, so that it has no diagonal edge: a layer of flat cells
// then has no face whose normal crosses the layer between nodes side by side along it.
// Throws MeshError naming the element or face for a degenerate, inverted or (a quadrilateral) non-convex
// element, a node index out of range, or a boundary face that is not a face of the mesh's boundary.
DualMesh build_dual_mesh(int dim, long n_nodes, const double* x, long n_elements, const long* elements, long n_faces,
                         const long* faces, const int* face_tags, int element_nodes = 0);

}  // namespace cfd
