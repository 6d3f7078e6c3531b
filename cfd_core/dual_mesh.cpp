#include "dual_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <unordered_map>

#include "dual_faces.hpp"

namespace cfd {

namespace {

using namespace dual;

std::string message(const char* format, long a, double b = 0.0) {
    char text[256];
    std::snprintf(text, sizeof text, format, a, b);
    return text;
}

// a quadrilateral's signed area (counter-clockwise > 0), by the shoelace formula
double quadrilateral_area(const Point* p) {
    double twice = 0.0;
    for (int a = 0; a < 4; a++) {
        const Point& q = p[a];
        const Point& r = p[(a + 1) % 4];
        twice += q[0] * r[1] - r[0] * q[1];
    }
    return 0.5 * twice;
}

// A quadrilateral's median dual: per node the part (node, its sides' midpoints, the mean of the four
// nodes), per side the segment from its midpoint to the mean. A corner that does not turn the way
// the cell's sign `measure` does (a non-convex or folded cell) is an error; in a convex cell the mean
// is inside, so every part has the cell's sign.
template <class Add>
void add_quadrilateral(const long* v, const Point* p, double measure, long e, std::vector<double>& volume, Add& add) {
    const Point c = mean({p[0], p[1], p[2], p[3]});
    for (int a = 0; a < 4; a++) {
        const int b = (a + 1) % 4, before = (a + 3) % 4;
        const Point in = sub(p[a], p[before]), out = sub(p[b], p[a]);
        if (!((in[0] * out[1] - in[1] * out[0]) * measure > 0))
            throw MeshError(message("element %ld is not convex (its corner at node %g)", e, (double)a));
        const Point corner[4] = {p[a], mean({p[a], p[b]}), c, mean({p[before], p[a]})};
        volume[v[a]] += std::fabs(quadrilateral_area(corner));
        add(v[a], v[b], dual_face(2, p, nullptr, c, a, b));
    }
}

struct EdgeKey {
    long i, j;
    bool operator==(const EdgeKey& o) const { return i == o.i && j == o.j; }
};
struct EdgeHash {
    size_t operator()(const EdgeKey& k) const { return std::hash<long>()(k.i * 1000003L ^ k.j); }
};

}  // namespace

DualMesh build_dual_mesh(int dim, long n_nodes, const double* x, long n_elements, const long* elements, long n_faces,
                         const long* faces, const int* face_tags, int element_nodes) {
    if (dim != 2 && dim != 3) throw MeshError(message("dimension %ld is not 2 or 3", dim));
    const int nv = element_nodes ? element_nodes : dim + 1;
    if (nv != dim + 1 && !(dim == 2 && nv == 4))
        throw MeshError(message("%ld nodes per element: 2D takes 3 or 4, 3D 4", nv));
    DualMesh mesh;
    mesh.dim = dim;
    mesh.element_nodes = nv;
    mesh.n_nodes = n_nodes;
    mesh.x.assign(x, x + dim * n_nodes);
    mesh.volume.assign(n_nodes, 0.0);
    for (long e = 0; e < n_elements * nv; e++)
        if (elements[e] < 0 || elements[e] >= n_nodes)
            throw MeshError(message("element %ld refers to a node out of range", e / nv));
    // a characteristic size for the degeneracy threshold: the bounding box's largest side
    double extent = 0.0;
    for (int k = 0; k < dim; k++) {
        double lo = x[k], hi = x[k];
        for (long i = 0; i < n_nodes; i++) lo = std::min(lo, x[dim * i + k]), hi = std::max(hi, x[dim * i + k]);
        extent = std::max(extent, hi - lo);
    }
    // orientation: every element must have the sign of the first (gmsh orients consistently)
    double reference_sign = 0.0;
    std::unordered_map<EdgeKey, long, EdgeHash> edge_index;
    std::vector<double> normals;
    auto add = [&](long a, long b, const Point& n_ab) {  // dual-face normal, oriented from a to b
        const bool flip = a > b;
        const EdgeKey key{std::min(a, b), std::max(a, b)};
        auto found = edge_index.find(key);
        long index;
        if (found == edge_index.end()) {
            index = (long)edge_index.size();
            edge_index.emplace(key, index);
            mesh.edges.push_back(key.i);
            mesh.edges.push_back(key.j);
            normals.insert(normals.end(), {0.0, 0.0, 0.0});
        } else {
            index = found->second;
        }
        for (int k = 0; k < 3; k++) normals[3 * index + k] += flip ? -n_ab[k] : n_ab[k];
    };
    std::vector<Point> p(nv);
    const bool quadrilaterals = nv == 4 && dim == 2;
    for (long e = 0; e < n_elements; e++) {
        const long* v = elements + nv * e;
        for (int a = 0; a < nv; a++) p[a] = point(x, dim, v[a]);
        const bool quadrilateral = quadrilaterals && v[3] != v[2];
        if (quadrilaterals && (v[0] == v[1] || v[0] == v[2] || v[0] == v[3] || v[1] == v[2] || v[1] == v[3]))
            throw MeshError(message("element %ld repeats a node (a triangle among quadrilaterals repeats its last)", e));
        const double measure = quadrilateral ? quadrilateral_area(p.data()) : signed_measure(dim, p.data());
        // degenerate: no measure against the element's own longest edge (a boundary layer's flat cells
        // have 1e-4 of it, a collapsed one round-off), never below the mesh's extent's round-off
        double longest = 0.0;
        for (int a = 0; a < nv; a++)
            for (int b = a + 1; b < nv; b++) {
                double d2 = 0.0;
                for (int k = 0; k < 3; k++) d2 += (p[b][k] - p[a][k]) * (p[b][k] - p[a][k]);
                longest = std::max(longest, std::sqrt(d2));
            }
        const double tiny = std::max(1e-12 * std::pow(longest, dim), 1e-30 * std::pow(std::max(extent, 1e-300), dim));
        if (!(std::fabs(measure) > tiny))
            throw MeshError(message("element %ld is degenerate (measure %g)", e, measure));
        if (reference_sign == 0.0) reference_sign = measure > 0 ? 1.0 : -1.0;
        if (measure * reference_sign < 0)
            throw MeshError(message("element %ld is inverted (signed measure %g against the mesh's orientation)", e,
                                    measure));
        if (quadrilateral) {
            add_quadrilateral(v, p.data(), measure, e, mesh.volume, add);
            continue;
        }
        const int ns = dim + 1;  // a simplex's nodes (a triangle given as a quadrilateral: its first three)
        const double size = std::fabs(measure);
        for (int a = 0; a < ns; a++) mesh.volume[v[a]] += size / ns;
        const Point c = centroid(dim, p.data());
        Point third[4];
        thirds(ns, p.data(), third);
        for (int a = 0; a < ns; a++)
            for (int b = a + 1; b < ns; b++) {
                const Point n = dual_face(dim, p.data(), third, c, a, b);
                add(v[a], v[b], n);
            }
    }
    // edges sorted by their nodes: with the nodes in bandwidth-reducing order, an edge loop then
    // walks the node arrays nearly in sequence instead of in the elements' order
    std::vector<long> order(mesh.n_edges());
    std::iota(order.begin(), order.end(), 0L);
    std::sort(order.begin(), order.end(), [&](long a, long b) {
        return std::make_pair(mesh.edges[2 * a], mesh.edges[2 * a + 1]) < std::make_pair(mesh.edges[2 * b], mesh.edges[2 * b + 1]);
    });
    std::vector<long> sorted_edges(2 * order.size());
    mesh.edge_normal.resize(dim * order.size());
    for (size_t e = 0; e < order.size(); e++) {
        const long from = order[e];
        sorted_edges[2 * e] = mesh.edges[2 * from], sorted_edges[2 * e + 1] = mesh.edges[2 * from + 1];
        for (int k = 0; k < dim; k++) mesh.edge_normal[dim * e + k] = normals[3 * from + k];
    }
    mesh.edges = std::move(sorted_edges);
    // boundary: each face's outward normal shared equally by its nodes (exact for the median dual of
    // a planar face); outward is away from the element's centroid, found through the node sums
    std::vector<Point> closure(n_nodes, Point{0.0, 0.0, 0.0});  // sum of edge normals leaving each node
    for (long e = 0; e < mesh.n_edges(); e++) {
        const long i = mesh.edges[2 * e], j = mesh.edges[2 * e + 1];
        for (int k = 0; k < dim; k++) {
            closure[i][k] += mesh.edge_normal[dim * e + k];
            closure[j][k] -= mesh.edge_normal[dim * e + k];
        }
    }
    std::map<std::pair<long, int>, size_t> slot;
    for (long f = 0; f < n_faces; f++) {
        const long* v = faces + dim * f;
        for (int a = 0; a < dim; a++)
            if (v[a] < 0 || v[a] >= n_nodes) throw MeshError(message("boundary face %ld refers to a node out of range", f));
        Point n = face_normal(dim, x, v);
        // outward: a node's dual cell closes as sum_j n_ij + b_i = 0, so the outward boundary normal
        // points against the sum of the node's edge normals
        double along = 0.0;
        for (int a = 0; a < dim; a++) along += dotp(n, closure[v[a]]);
        if (along > 0)
            for (double& nk : n) nk = -nk;
        for (int a = 0; a < dim; a++) {
            const auto key = std::make_pair(v[a], face_tags[f]);
            auto found = slot.find(key);
            if (found == slot.end()) {
                found = slot.emplace(key, mesh.boundary.size()).first;
                mesh.boundary.push_back(BoundaryNode{v[a], face_tags[f], {0.0, 0.0, 0.0}});
            }
            BoundaryNode& node = mesh.boundary[found->second];
            for (int k = 0; k < 3; k++) node.normal[k] += n[k] / dim;
        }
    }
    // closure check: a boundary face list that misses part of the boundary leaves cells open
    std::vector<Point> open = closure;
    for (const BoundaryNode& node : mesh.boundary)
        for (int k = 0; k < 3; k++) open[node.node][k] += node.normal[k];
    for (long i = 0; i < n_nodes; i++) {
        const double size = std::pow(mesh.volume[i], (dim - 1.0) / dim);
        if (std::sqrt(dotp(open[i], open[i])) > 1e-8 * size)
            throw MeshError(message("the dual cell of node %ld does not close (%g): a boundary face is missing or a face "
                                    "is not on the boundary",
                                    i, std::sqrt(dotp(open[i], open[i]))));
    }
    return mesh;
}

}  // namespace cfd
