#include "dual_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "dual_faces.hpp"

namespace cfd {

namespace {

using namespace dual;

long edge_of(const DualMesh& mesh, long i, long j) {
    const long a = std::min(i, j), b = std::max(i, j);
    long lo = 0, hi = mesh.n_edges();
    while (lo < hi) {  // the edges are sorted by their nodes (build_dual_mesh)
        const long mid = (lo + hi) / 2;
        const long ma = mesh.edges[2 * mid], mb = mesh.edges[2 * mid + 1];
        if (ma < a || (ma == a && mb < b)) lo = mid + 1;
        else hi = mid;
    }
    if (lo == mesh.n_edges() || mesh.edges[2 * lo] != a || mesh.edges[2 * lo + 1] != b)
        throw MeshError("edge (" + std::to_string(a) + ", " + std::to_string(b) + ") is not an edge of the dual mesh");
    return lo;
}

Point scaled(const Point& p, double s) { return {s * p[0], s * p[1], s * p[2]}; }
Point sum(const Point& a, const Point& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }

// the positions of an element's (or face's) nodes at the start, the middle and the end of the motion
struct Positions {
    Point at[3][4];  // [time: 0, 1/2, 1][local node]
    Point delta[4];  // end - start
};

Positions positions(int dim, const double* x_from, const double* x_to, const long* v, int count) {
    Positions p;
    for (int a = 0; a < count; a++) {
        p.at[0][a] = point(x_from, dim, v[a]);
        p.at[2][a] = point(x_to, dim, v[a]);
        p.delta[a] = sub(p.at[2][a], p.at[0][a]);
        p.at[1][a] = sum(p.at[0][a], scaled(p.delta[a], 0.5));
    }
    return p;
}

// The time integral of a facet's area-weighted normal over the motion: its normal is linear in time in
// 2D (the midpoint rule is exact) and quadratic in 3D (Simpson's rule is exact). normal(t) gives it at
// time level t (0, 1, 2 for the start, the middle, the end).
template <class Normal>
Point integrated_normal(int dim, Normal normal) {
    if (dim == 2) return normal(1);
    const Point n0 = normal(0), n1 = normal(1), n2 = normal(2);
    Point n;
    for (int k = 0; k < 3; k++) n[k] = (n0[k] + 4.0 * n1[k] + n2[k]) / 6.0;
    return n;
}

// A tetrahedron's local edge (a, b), its other two nodes o1 < o2, and whether (p_o1 - m) x (p_o2 - m)
// (m the edge's midpoint) points from a to b in a tetrahedron of positive measure. Every point is an
// affine combination of the vertices, so the sign of that triple product is the measure's times a
// constant of the local edge: one tetrahedron gives them all (and the elements of a mesh share its
// orientation: an inverted one is refused before it is swept).
struct TetrahedronEdges {
    int a[6], b[6], o1[6], o2[6];
    double side[6];
    TetrahedronEdges() {
        const Point p[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        int local = 0;
        for (int i = 0; i < 4; i++)
            for (int j = i + 1; j < 4; j++, local++) {
                int others[2], n = 0;
                for (int k = 0; k < 4; k++)
                    if (k != i && k != j) others[n++] = k;
                a[local] = i, b[local] = j, o1[local] = others[0], o2[local] = others[1];
                const Point m = mean({p[i], p[j]});
                side[local] = dotp(cross(sub(p[others[0]], m), sub(p[others[1]], m)), sub(p[j], p[i])) < 0 ? -1.0 : 1.0;
            }
    }
};

// A tetrahedron's six edges' swept volumes (its dual faces' parts, oriented from the edge's first
// local node to its second, then to the edges' own orientation). The dual face of edge (a, b) is the
// two triangles (m, g, c), g the centroids of the faces (a, b, o1) and (a, b, o2), c the element's.
// With e1 = p_o1 - m and e2 = p_o2 - m (g - m = e/3, c - m = (e1 + e2)/4), each triangle's
// area-weighted normal is (e1 x e2) / 24 turned towards b (the face's, both, / 12); its vertices
// moving on straight lines (e changing by de over the motion), its time integral is
// (e1 x e2 + de1 x de2 / 12) / 24 with e1, e2 halfway (exact: the normal is quadratic in time). Times each triangle's vertices' mean displacement, summed over the two, it is the volume the
// face sweeps: N . (13 (d_a + d_b) + 5 (d_o1 + d_o2)) / 18 / 24. orientation: the elements' (+1 or -1,
// DualTopology::reference_sign).
void part_3d(const double* x_from, const double* x_to, const long* v, double orientation, double* out) {
    static const TetrahedronEdges edges;
    Point p[4], d[4];  // halfway, and the displacement
    for (int a = 0; a < 4; a++) {
        const Point from = point(x_from, 3, v[a]);
        d[a] = sub(point(x_to, 3, v[a]), from);
        p[a] = sum(from, scaled(d[a], 0.5));
    }
    for (int local = 0; local < 6; local++) {
        const int a = edges.a[local], b = edges.b[local], o1 = edges.o1[local], o2 = edges.o2[local];
        const Point m = scaled(sum(p[a], p[b]), 0.5), dm = scaled(sum(d[a], d[b]), 0.5);
        const Point e1 = sub(p[o1], m), e2 = sub(p[o2], m), de1 = sub(d[o1], dm), de2 = sub(d[o2], dm);
        const Point n = sum(cross(e1, e2), scaled(cross(de1, de2), 1.0 / 12.0));
        const Point moved = sum(scaled(sum(d[a], d[b]), 13.0), scaled(sum(d[o1], d[o2]), 5.0));
        const double swept = orientation * edges.side[local] * dotp(n, moved) / (18.0 * 24.0);
        out[local] = v[a] > v[b] ? -swept : swept;
    }
}

// A triangle's three edges' swept areas: the segment from the edge's midpoint to the centroid, its
// normal linear in time (the midpoint rule exact)
void part_2d(const double* x_from, const double* x_to, const long* v, double* out) {
    const Positions p = positions(2, x_from, x_to, v, 3);
    Point c[3];
    for (int s = 0; s < 3; s++) c[s] = centroid(2, p.at[s]);
    const Point dc = centroid(2, p.delta);
    int local = 0;
    for (int a = 0; a < 3; a++)
        for (int b = a + 1; b < 3; b++, local++) {
            const Point along = sub(p.at[1][b], p.at[1][a]);
            const Point n = dual_facet(2, p.at[1], nullptr, c[1], a, b, 0);
            const double side = dotp(n, along) < 0 ? -1.0 : 1.0;
            const double swept = side * dotp(n, mean({mean({p.delta[a], p.delta[b]}), dc}));
            out[local] = v[a] > v[b] ? -swept : swept;
        }
}

}  // namespace

DualTopology dual_topology(const DualMesh& mesh, long n_elements, const long* elements, long n_faces, const long* faces,
                           const int* face_tags) {
    DualTopology t;
    const int dim = mesh.dim, nv = dim + 1;
    if (mesh.element_nodes != nv)
        throw MeshError("the moving mesh is built on simplices, and this mesh is of quadrilaterals");
    t.dim = dim;
    t.elements.assign(elements, elements + nv * n_elements);
    t.faces.assign(faces, faces + dim * n_faces);
    for (long e = 0; e < n_elements; e++) {
        const long* v = elements + nv * e;
        if (e == 0) {
            Point p[4];
            for (int a = 0; a < nv; a++) p[a] = point(mesh.x.data(), dim, v[a]);
            t.reference_sign = signed_measure(dim, p) > 0 ? 1.0 : -1.0;
        }
        for (int a = 0; a < nv; a++)
            for (int b = a + 1; b < nv; b++) t.element_edges.push_back(edge_of(mesh, v[a], v[b]));
    }
    auto csr = [](long rows, const std::vector<long>& row_of, std::vector<long>& start, std::vector<long>& slots) {
        start.assign(rows + 1, 0);
        for (long r : row_of) start[r + 1]++;
        for (long r = 0; r < rows; r++) start[r + 1] += start[r];
        slots.resize(row_of.size());
        std::vector<long> fill(start.begin(), start.end() - 1);
        for (long k = 0; k < (long)row_of.size(); k++) slots[fill[row_of[k]]++] = k;  // k in element order
    };
    csr(mesh.n_edges(), t.element_edges, t.edge_start, t.edge_slots);
    csr(mesh.n_nodes, t.elements, t.node_start, t.node_slots);
    std::map<std::pair<long, int>, long> entry;
    for (size_t k = 0; k < mesh.boundary.size(); k++) entry[{mesh.boundary[k].node, mesh.boundary[k].tag}] = (long)k;
    std::vector<Point> closure(mesh.n_nodes, Point{0.0, 0.0, 0.0});
    for (long e = 0; e < mesh.n_edges(); e++)
        for (int k = 0; k < dim; k++) {
            closure[mesh.edges[2 * e]][k] += mesh.edge_normal[dim * e + k];
            closure[mesh.edges[2 * e + 1]][k] -= mesh.edge_normal[dim * e + k];
        }
    for (long f = 0; f < n_faces; f++) {
        const long* v = faces + dim * f;
        const Point n = face_normal(dim, mesh.x.data(), v);
        double along = 0.0;  // outward as in build_dual_mesh: against the nodes' edge normals
        for (int a = 0; a < dim; a++) along += dotp(n, closure[v[a]]);
        t.face_sign.push_back(along > 0 ? -1 : 1);
        for (int a = 0; a < dim; a++) {
            auto found = entry.find({v[a], face_tags[f]});
            if (found == entry.end()) throw MeshError("boundary face " + std::to_string(f) + " is not in the dual mesh");
            t.face_entries.push_back(found->second);
        }
    }
    csr((long)mesh.boundary.size(), t.face_entries, t.entry_start, t.entry_slots);
    return t;
}

namespace {

// Per element: its measure-derived volume share and its dual faces' parts at x, turned towards each
// edge's second node (the construction's operations: at rest, build_dual_mesh's bits). Returns false
// if the element is not of the mesh's orientation.
template <int dim>
bool element_geometry(const DualTopology& t, const double* x, long e, double* volume, double* normals) {
    constexpr int nv = dim + 1;
    const long* v = &t.elements[nv * e];
    Point p[4];
    for (int a = 0; a < nv; a++) p[a] = point(x, dim, v[a]);
    const double measure = signed_measure(dim, p);
    *volume = std::fabs(measure) / nv;
    const Point c = centroid(dim, p);
    Point third[4];
    thirds(nv, p, third);
    int local = 0;
    for (int a = 0; a < nv; a++)
        for (int b = a + 1; b < nv; b++, local++) {
            const Point n = dual_face(dim, p, third, c, a, b);
            const bool flip = v[a] > v[b];
            for (int k = 0; k < 3; k++) normals[4 * local + k] = flip ? -n[k] : n[k];
        }
    return measure * t.reference_sign > 0.0;
}

// A boundary face's share for each of its nodes: the outward normal at x_to (parts[4 a + k], when
// geometry), and the volume swept from x_from to x_to (parts[4 a + 3], when x_from is given)
void face_parts(const DualTopology& t, const double* x_from, const double* x_to, bool geometry, long f, double* parts) {
    const int dim = t.dim;
    const long* v = &t.faces[dim * f];
    if (geometry) {
        const Point n = face_normal(dim, x_to, v);
        for (int a = 0; a < dim; a++)
            for (int k = 0; k < 3; k++) parts[4 * a + k] = t.face_sign[f] * n[k] / dim;
    }
    if (!x_from) return;
    const Positions p = positions(dim, x_from, x_to, v, dim);
    // the face's area-weighted normal at time level s, outward
    auto normal = [&](int s) {
        Point n = dim == 2 ? Point{p.at[s][1][1] - p.at[s][0][1], -(p.at[s][1][0] - p.at[s][0][0]), 0.0}
                           : scaled(cross(sub(p.at[s][1], p.at[s][0]), sub(p.at[s][2], p.at[s][0])), 0.5);
        return scaled(n, t.face_sign[f]);
    };
    const Point n = integrated_normal(dim, normal);
    for (int a = 0; a < dim; a++) {
        // node a's share of the face: half of it in 2D (the segment to the midpoint, its points'
        // mean displacement (3 d_a + d_b) / 4), a third in 3D (its centroid moves by
        // 11/18 d_a + 7/36 (d_b + d_c))
        Point moved;
        if (dim == 2) {
            moved = scaled(sum(scaled(p.delta[a], 3.0), p.delta[1 - a]), 0.25);
        } else {
            const int b = (a + 1) % 3, c = (a + 2) % 3;
            moved = sum(scaled(p.delta[a], 11.0 / 18.0), scaled(sum(p.delta[b], p.delta[c]), 7.0 / 36.0));
        }
        parts[4 * a + 3] = dotp(n, moved) / dim;
    }
}

[[noreturn]] void inverted_element(const DualTopology& t, const double* x, long e) {
    const int dim = t.dim, nv = dim + 1;
    Point p[4];
    for (int a = 0; a < nv; a++) p[a] = point(x, dim, t.elements[nv * e + a]);
    char text[200];
    std::snprintf(text, sizeof text, "element %ld is inverted (signed measure %g against the mesh's orientation)", e,
                  signed_measure(dim, p));
    throw MeshError(text);
}

}  // namespace

// Each element's (face's) parts go to (normal, swept) slots, gathered in element (face) order.
void move_dual_geometry(const DualTopology& t, const double* x_from, const double* x_to, DualMesh* mesh,
                        std::vector<double>* edge, std::vector<double>* boundary) {
    const int dim = t.dim, nv = dim + 1, nl = nv * dim / 2;
    const long ne = t.n_elements(), nf = t.n_faces();
    const bool geometry = mesh != nullptr, sweep = x_from != nullptr;
    if (sweep && !(edge && boundary)) throw std::invalid_argument("move_dual_geometry: a sweep needs its outputs");
    if (!geometry && !sweep) return;
    // the slots' components this call writes (and gathers): the normal's 0-2, the swept volume's 3
    const int first_part = geometry ? 0 : 3, end_part = sweep ? 4 : 3;
    // kept between calls: a moving mesh calls this every step, and fresh pages cost more than the work
    // (per calling thread: the loops below use the calling thread's through these pointers)
    static thread_local std::vector<double> part_buffer, volume_buffer, face_buffer;
    part_buffer.resize((size_t)ne * nl * 4), volume_buffer.resize(ne), face_buffer.resize((size_t)nf * dim * 4);
    double* const part = part_buffer.data();
    double* const part_volume = volume_buffer.data();
    double* const face_part = face_buffer.data();
    long inverted = ne;
#pragma omp parallel for schedule(static) reduction(min : inverted)
    for (long e = 0; e < ne; e++) {
        double* slots = part + (size_t)nl * 4 * e;
        if (geometry && !(dim == 2 ? element_geometry<2> : element_geometry<3>)(t, x_to, e, part_volume + e, slots))
            inverted = std::min(inverted, e);
        if (sweep) {
            double swept[6];
            const long* v = &t.elements[nv * e];
            if (dim == 2) part_2d(x_from, x_to, v, swept);
            else part_3d(x_from, x_to, v, t.reference_sign, swept);
            for (int l = 0; l < nl; l++) slots[4 * l + 3] = swept[l];
        }
    }
    if (inverted < ne) inverted_element(t, x_to, inverted);
#pragma omp parallel for schedule(static)
    for (long f = 0; f < nf; f++) face_parts(t, x_from, x_to, geometry, f, face_part + (size_t)dim * 4 * f);
    if (geometry) std::copy(x_to, x_to + dim * mesh->n_nodes, mesh->x.begin());
    const long n_edges = (long)t.edge_start.size() - 1, n_nodes = (long)t.node_start.size() - 1;
    const long n_entries = (long)t.entry_start.size() - 1;
    if (sweep) edge->resize(n_edges), boundary->resize(n_entries);  // every entry written below
#pragma omp parallel for schedule(static)
    for (long k = 0; k < n_edges; k++) {
        double n[4] = {0.0, 0.0, 0.0, 0.0};
        for (long s = t.edge_start[k]; s < t.edge_start[k + 1]; s++)
            for (int c = first_part; c < end_part; c++) n[c] += part[(size_t)t.edge_slots[s] * 4 + c];
        if (geometry)
            for (int c = 0; c < dim; c++) mesh->edge_normal[dim * k + c] = n[c];
        if (sweep) (*edge)[k] = n[3];
    }
    if (geometry) {
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n_nodes; i++) {
            double volume = 0.0;
            for (long s = t.node_start[i]; s < t.node_start[i + 1]; s++) volume += part_volume[t.node_slots[s] / nv];
            mesh->volume[i] = volume;
        }
    }
#pragma omp parallel for schedule(static)
    for (long k = 0; k < n_entries; k++) {
        double n[4] = {0.0, 0.0, 0.0, 0.0};
        for (long s = t.entry_start[k]; s < t.entry_start[k + 1]; s++)
            for (int c = first_part; c < end_part; c++) n[c] += face_part[(size_t)t.entry_slots[s] * 4 + c];
        if (geometry) mesh->boundary[k].normal = {n[0], n[1], n[2]};
        if (sweep) (*boundary)[k] = n[3];
    }
}

void update_dual_geometry(const DualTopology& t, const double* x, DualMesh& mesh) {
    move_dual_geometry(t, nullptr, x, &mesh, nullptr, nullptr);
}

void swept_volumes(const DualTopology& t, const double* x_from, const double* x_to, std::vector<double>& edge,
                   std::vector<double>& boundary) {
    move_dual_geometry(t, x_from, x_to, nullptr, &edge, &boundary);
}

}  // namespace cfd
