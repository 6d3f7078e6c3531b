// dual_faces.hpp: the median dual's pieces of one simplex, shared by the mesh's construction
// (dual_mesh.cpp) and its motion (dual_geometry.cpp), so that both compute them with the same
// operations: the element's signed measure, the dual face of each of its edges, a boundary face's
// normal. Points are 3-vectors (third component 0 in 2D).
#pragma once

#include <array>
#include <initializer_list>

namespace cfd::dual {

using Point = std::array<double, 3>;

inline Point point(const double* x, int dim, long i) {
    Point p{0.0, 0.0, 0.0};
    for (int k = 0; k < dim; k++) p[k] = x[dim * i + k];
    return p;
}
inline Point sub(const Point& a, const Point& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Point cross(const Point& a, const Point& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double dotp(const Point& a, const Point& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Point mean(std::initializer_list<Point> points) {
    Point m{0.0, 0.0, 0.0};
    for (const Point& p : points)
        for (int k = 0; k < 3; k++) m[k] += p[k] / points.size();
    return m;
}
inline Point centroid(int dim, const Point* p) { return dim == 2 ? mean({p[0], p[1], p[2]}) : mean({p[0], p[1], p[2], p[3]}); }

// signed measure of a simplex: area in 2D (counter-clockwise > 0), volume in 3D (right-handed > 0)
inline double signed_measure(int dim, const Point* p) {
    if (dim == 2) return 0.5 * ((p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]));
    return dotp(sub(p[1], p[0]), cross(sub(p[2], p[0]), sub(p[3], p[0]))) / 6.0;
}

// Each point's coordinates divided by 3, as mean() divides them: a face's centroid summed from these
// is mean()'s bits, with one division per vertex of the element instead of one per facet.
inline void thirds(int count, const Point* p, Point* third) {
    for (int a = 0; a < count; a++)
        for (int k = 0; k < 3; k++) third[a][k] = p[a][k] / 3.0;
}

// The facet f (0 in 2D; 0 or 1 in 3D) of the dual face of edge (a, b) inside the element of points p
// (and their thirds, 3D only) with centroid c, area-weighted, before it is turned towards b: in 2D the
// segment from the edge's midpoint m to c, in 3D the triangle (m, g, c) with g the centroid of the
// face (a, b, o), o the element's f-th other node.
inline Point dual_facet(int dim, const Point* p, const Point* third, const Point& c, int a, int b, int f) {
    const Point m = mean({p[a], p[b]});
    if (dim == 2) {
        const Point t = sub(c, m);
        return {t[1], -t[0], 0.0};
    }
    int o = 0;
    for (int seen = -1; o < dim + 1; o++)
        if (o != a && o != b && ++seen == f) break;
    Point g{0.0, 0.0, 0.0};  // mean({p[a], p[b], p[o]})
    for (int k = 0; k < 3; k++) g[k] = ((g[k] + third[a][k]) + third[b][k]) + third[o][k];
    return cross(sub(g, m), sub(c, m));
}

// the dual face of edge (a, b) inside the element, area-weighted, turned towards b
inline Point dual_face(int dim, const Point* p, const Point* third, const Point& c, int a, int b) {
    const Point along = sub(p[b], p[a]);
    Point n{0.0, 0.0, 0.0};
    if (dim == 2) {
        n = dual_facet(dim, p, third, c, a, b, 0);
    } else {  // the two triangles, each turned towards b before they are added (their vertex orders differ)
        for (int f = 0; f < 2; f++) {
            const Point t = dual_facet(dim, p, third, c, a, b, f);
            const double side = dotp(t, along) < 0 ? -0.5 : 0.5;
            for (int k = 0; k < 3; k++) n[k] += side * t[k];
        }
    }
    if (dotp(n, along) < 0)
        for (double& nk : n) nk = -nk;
    return n;
}

// the area-weighted normal of a boundary face (dim nodes v), in the face's node order: (b - a) turned
// clockwise in 2D, (b - a) x (c - a) / 2 in 3D
inline Point face_normal(int dim, const double* x, const long* v) {
    if (dim == 2) {
        const Point a = point(x, dim, v[0]), b = point(x, dim, v[1]);
        return {b[1] - a[1], -(b[0] - a[0]), 0.0};
    }
    const Point a = point(x, dim, v[0]), b = point(x, dim, v[1]), c = point(x, dim, v[2]);
    Point n = cross(sub(b, a), sub(c, a));
    for (double& nk : n) nk *= 0.5;
    return n;
}

}  // namespace cfd::dual
