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

// A triangle facet (P1, P2, P3) whose vertices move on straight lines by d1, d2, d3: the time
// integral over the motion of its area-weighted normal, with A = P2 - P1 and B = P3 - P1 linear in
// time, is A0 x B0 + (A0 x dB + dA x B0) / 2 + dA x dB / 3 (exact), halved; times the facet's
// points' mean displacement it is the volume the facet sweeps. side: the facet turned towards
// `along` at the start.
double swept_facet(const Point& p1, const Point& p2, const Point& p3, const Point& d1, const Point& d2,
                   const Point& d3, const Point& along) {
    const Point A = sub(p2, p1), B = sub(p3, p1), dA = sub(d2, d1), dB = sub(d3, d1);
    const Point n0 = cross(A, B), n1 = sum(cross(A, dB), cross(dA, B)), n2 = cross(dA, dB);
    Point n;
    for (int k = 0; k < 3; k++) n[k] = 0.5 * (n0[k] + 0.5 * n1[k] + n2[k] / 3.0);
    const double side = dotp(n0, along) < 0 ? -1.0 : 1.0;
    return side * dotp(n, mean({d1, d2, d3}));
}

// A tetrahedron's six edges' swept volumes (its dual faces' parts, oriented from the edge's first
// local node to its second, then to the edges' own orientation)
void part_3d(const double* x_from, const double* x_to, const long* v, double* out) {
    Point p[4], d[4];
    for (int a = 0; a < 4; a++) p[a] = point(x_from, 3, v[a]), d[a] = sub(point(x_to, 3, v[a]), p[a]);
    const Point c = mean({p[0], p[1], p[2], p[3]}), dc = mean({d[0], d[1], d[2], d[3]});
    Point g[4], dg[4];  // the centroid of the face opposite each node
    for (int r = 0; r < 4; r++) {
        const int i = (r + 1) % 4, j = (r + 2) % 4, k = (r + 3) % 4;
        g[r] = mean({p[i], p[j], p[k]}), dg[r] = mean({d[i], d[j], d[k]});
    }
    int local = 0;
    for (int a = 0; a < 4; a++)
        for (int b = a + 1; b < 4; b++, local++) {
            const Point m = mean({p[a], p[b]}), dm = mean({d[a], d[b]}), along = sub(p[b], p[a]);
            double swept = 0.0;
            for (int r = 0; r < 4; r++)  // the two faces holding (a, b): those opposite the other nodes
                if (r != a && r != b) swept += swept_facet(m, g[r], c, dm, dg[r], dc, along);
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
            const Point n = dual_facet(2, p.at[1], c[1], a, b, 0);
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
    return t;
}

void update_dual_geometry(const DualTopology& t, const double* x, DualMesh& mesh) {
    const int dim = t.dim, nv = dim + 1, nl = nv * dim / 2;
    const long ne = t.n_elements();
    std::copy(x, x + dim * mesh.n_nodes, mesh.x.begin());
    // kept between calls: a moving mesh calls this every step, and fresh pages cost more than the work
    // (per calling thread: the loops below use the calling thread's through these pointers)
    static thread_local std::vector<double> normal_buffer, volume_buffer;
    normal_buffer.resize((size_t)ne * nl * 3), volume_buffer.resize(ne);
    double* const part_normal = normal_buffer.data();
    double* const part_volume = volume_buffer.data();
    long inverted = ne;
#pragma omp parallel for schedule(static) reduction(min : inverted)
    for (long e = 0; e < ne; e++) {
        const long* v = &t.elements[nv * e];
        Point p[4];
        for (int a = 0; a < nv; a++) p[a] = point(x, dim, v[a]);
        const double measure = signed_measure(dim, p);
        if (!(measure * t.reference_sign > 0.0)) inverted = std::min(inverted, e);
        part_volume[e] = std::fabs(measure) / nv;
        const Point c = centroid(dim, p);
        int local = 0;
        for (int a = 0; a < nv; a++)
            for (int b = a + 1; b < nv; b++, local++) {
                const Point n = dual_face(dim, p, c, a, b);
                const bool flip = v[a] > v[b];
                for (int k = 0; k < 3; k++) part_normal[((size_t)nl * e + local) * 3 + k] = flip ? -n[k] : n[k];
            }
    }
    if (inverted < ne) {
        const long* v = &t.elements[nv * inverted];
        Point p[4];
        for (int a = 0; a < nv; a++) p[a] = point(x, dim, v[a]);
        char text[200];
        std::snprintf(text, sizeof text, "element %ld is inverted (signed measure %g against the mesh's orientation)",
                      inverted, signed_measure(dim, p));
        throw MeshError(text);
    }
    const long n_edges = mesh.n_edges(), n_nodes = mesh.n_nodes;
#pragma omp parallel for schedule(static)
    for (long edge = 0; edge < n_edges; edge++) {
        double n[3] = {0.0, 0.0, 0.0};
        for (long s = t.edge_start[edge]; s < t.edge_start[edge + 1]; s++)
            for (int k = 0; k < dim; k++) n[k] += part_normal[(size_t)t.edge_slots[s] * 3 + k];
        for (int k = 0; k < dim; k++) mesh.edge_normal[dim * edge + k] = n[k];
    }
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n_nodes; i++) {
        double volume = 0.0;
        for (long s = t.node_start[i]; s < t.node_start[i + 1]; s++) volume += part_volume[t.node_slots[s] / nv];
        mesh.volume[i] = volume;
    }
    for (BoundaryNode& b : mesh.boundary) b.normal = {0.0, 0.0, 0.0};
    for (long f = 0; f < t.n_faces(); f++) {
        const Point n = face_normal(dim, x, &t.faces[dim * f]);
        for (int a = 0; a < dim; a++) {
            BoundaryNode& node = mesh.boundary[t.face_entries[dim * f + a]];
            for (int k = 0; k < 3; k++) node.normal[k] += t.face_sign[f] * n[k] / dim;
        }
    }
}

void swept_volumes(const DualTopology& t, const double* x_from, const double* x_to, std::vector<double>& edge,
                   std::vector<double>& boundary, long n_edges, long n_entries) {
    const int dim = t.dim, nv = dim + 1;
    const int nl = nv * dim / 2;
    const long ne = t.n_elements();
    static thread_local std::vector<double> buffer;  // kept between calls, as update_dual_geometry's
    buffer.resize((size_t)ne * nl);
    double* const part = buffer.data();
    edge.assign(n_edges, 0.0);
    boundary.assign(n_entries, 0.0);
#pragma omp parallel for schedule(static)
    for (long e = 0; e < ne; e++) {
        const long* v = &t.elements[nv * e];
        if (dim == 2) {
            part_2d(x_from, x_to, v, part + (size_t)nl * e);
        } else {
            part_3d(x_from, x_to, v, part + (size_t)nl * e);
        }
    }
#pragma omp parallel for schedule(static)
    for (long k = 0; k < n_edges; k++) {
        double sum = 0.0;
        for (long s = t.edge_start[k]; s < t.edge_start[k + 1]; s++) sum += part[t.edge_slots[s]];
        edge[k] = sum;
    }
    for (long f = 0; f < t.n_faces(); f++) {
        const long* v = &t.faces[dim * f];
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
            boundary[t.face_entries[dim * f + a]] += dotp(n, moved) / dim;
        }
    }
}

}  // namespace cfd
