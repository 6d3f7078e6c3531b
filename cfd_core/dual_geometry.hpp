// dual_geometry.hpp: the median dual of a mesh whose nodes move and whose connectivity does not. The
// topology (which edge and which boundary entry each element and boundary face feeds) is found once
// from the mesh at rest; the geometry of any node positions is then one pass over the elements and
// faces, with the construction's own formulas (dual_faces.hpp). The swept volumes of the dual faces
// between two positions (the nodes moving on straight lines) are exact, so that a cell's volume change
// is the sum of its faces' swept volumes to round-off: the discrete geometric conservation law is
// built on that identity (moving_mesh.hpp).
#pragma once

#include <vector>

#include "dual_mesh.hpp"

namespace cfd {

struct DualTopology {
    int dim = 2;
    std::vector<long> elements;       // n_elements x (dim + 1)
    std::vector<long> element_edges;  // per element and local edge (a < b, in the construction's order): its edge
    std::vector<long> faces;          // n_faces x dim
    std::vector<long> face_entries;   // per face and node: its boundary entry
    std::vector<signed char> face_sign;  // +1 if the face's node order gives its outward normal at rest
    // the gathers of the elements' parts, in element order (so that a sum over them in parallel is
    // the serial sum's bits): per edge its (element x local edge) slots, per node its (element x
    // local node) slots, as CSR
    std::vector<long> edge_start, edge_slots, node_start, node_slots;
    // per boundary entry its (face x face node) slots, in face order
    std::vector<long> entry_start, entry_slots;
    double reference_sign = 1.0;      // the orientation of the elements at rest
    long n_elements() const { return (long)elements.size() / (dim + 1); }
    long n_faces() const { return (long)faces.size() / dim; }
};

// The topology of `mesh` (built by build_dual_mesh from these elements and faces).
DualTopology dual_topology(const DualMesh& mesh, long n_elements, const long* elements, long n_faces, const long* faces,
                           const int* face_tags);

// mesh's x, edge normals, volumes and boundary normals for the node positions x (n_nodes x dim).
// Throws MeshError naming the first element whose measure is not of the mesh's orientation.
void update_dual_geometry(const DualTopology& topology, const double* x, DualMesh& mesh);

// The volumes the dual faces sweep while the nodes move on straight lines from x_from to x_to: per
// edge, positive when its face moves towards the edge's second node; per boundary entry, positive
// outward. For every node, sum of sign * edge + its entries = V(x_to) - V(x_from) to round-off. The
// elements at x_from must be of the mesh's orientation (the levels a step sweeps between are
// checked first).
void swept_volumes(const DualTopology& topology, const double* x_from, const double* x_to, std::vector<double>& edge,
                   std::vector<double>& boundary);

// Both in one pass over the elements and one over the faces (a step's new level and its sweep to it:
// the nodes gathered once): mesh's geometry at x_to, and edge and boundary swept from x_from to x_to
// (mesh, or x_from, may be nullptr to skip that part). Each element's and face's parts are computed in
// parallel and gathered per edge, node and entry in element (face) order, so the results are the same
// bits on any number of threads.
void move_dual_geometry(const DualTopology& topology, const double* x_from, const double* x_to, DualMesh* mesh,
                        std::vector<double>* edge, std::vector<double>* boundary);

}  // namespace cfd
