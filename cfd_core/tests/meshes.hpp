// meshes.hpp: small meshes for the unit tests: a rectangle of triangles (or quadrilaterals) and a box of
// tetrahedra (Kuhn's six per cube), optionally with the interior nodes moved, their boundary faces
// tagged 0 on the bottom (y = 0 in 2D, z = 0 in 3D) and 1 elsewhere.
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "dual_mesh.hpp"

namespace cfd::test {

struct TestMesh {
    int dim = 2;
    long nodes = 0;
    std::vector<double> x;
    std::vector<long> elements, faces;
    std::vector<int> tags;
    int element_nodes = 0;  // 0: simplices (dim + 1), 4 in 2D: quadrilaterals
    DualMesh dual() const {
        const int nv = element_nodes ? element_nodes : dim + 1;
        return build_dual_mesh(dim, nodes, x.data(), (long)elements.size() / nv, elements.data(),
                               (long)faces.size() / dim, faces.data(), tags.data(), element_nodes);
    }
};

namespace detail {

inline double measure(const TestMesh& m, const long* e) {
    auto X = [&](long i, int k) { return m.x[m.dim * e[i] + k]; };
    if (m.dim == 2) return (X(1, 0) - X(0, 0)) * (X(2, 1) - X(0, 1)) - (X(2, 0) - X(0, 0)) * (X(1, 1) - X(0, 1));
    double a[3], b[3], c[3];
    for (int k = 0; k < 3; k++) a[k] = X(1, k) - X(0, k), b[k] = X(2, k) - X(0, k), c[k] = X(3, k) - X(0, k);
    return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
}

// positive orientation, and the faces that belong to one element only, tagged by where they lie
inline void finish(TestMesh& m) {
    const int nv = m.dim + 1;
    std::map<std::vector<long>, int> count;  // per face (its sorted nodes): the elements that hold it
    for (size_t e = 0; e < m.elements.size(); e += nv) {
        if (measure(m, &m.elements[e]) < 0) std::swap(m.elements[e], m.elements[e + 1]);
        for (int skip = 0; skip < nv; skip++) {
            std::vector<long> face;
            for (int k = 0; k < nv; k++)
                if (k != skip) face.push_back(m.elements[e + k]);
            std::sort(face.begin(), face.end());
            count[face]++;
        }
    }
    for (const auto& [face, elements] : count) {
        if (elements != 1) continue;
        bool bottom = true;
        for (long node : face) bottom = bottom && std::fabs(m.x[m.dim * node + m.dim - 1]) < 1e-12;
        m.faces.insert(m.faces.end(), face.begin(), face.end());
        m.tags.push_back(bottom ? 0 : 1);
    }
}

}  // namespace detail

// [0, lx] x [0, ly], nx x ny squares of two triangles; jitter moves the interior nodes smoothly
inline TestMesh rectangle(int nx, int ny, double lx = 1.0, double ly = 1.0, double jitter = 0.0) {
    TestMesh m;
    m.dim = 2;
    m.nodes = (long)(nx + 1) * (ny + 1);
    auto id = [&](int i, int j) { return (long)j * (nx + 1) + i; };
    for (int j = 0; j <= ny; j++)
        for (int i = 0; i <= nx; i++) {
            const bool inside = i > 0 && i < nx && j > 0 && j < ny;
            const double s = inside ? jitter * std::sin(3.1 * i + 1.7 * j) : 0.0, t = inside ? jitter * std::cos(2.3 * i - 0.9 * j) : 0.0;
            m.x.push_back((i + s) * lx / nx);
            m.x.push_back((j + t) * ly / ny);
        }
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            const long a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
            for (long v : {a, b, c, a, c, d}) m.elements.push_back(v);
        }
    detail::finish(m);
    return m;
}

// the rectangle's squares as quadrilaterals (the same nodes and boundary faces, no diagonals)
inline TestMesh quadrilaterals(int nx, int ny, double lx = 1.0, double ly = 1.0, double jitter = 0.0) {
    TestMesh m = rectangle(nx, ny, lx, ly, jitter);
    m.elements.clear();
    m.element_nodes = 4;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            const long a = (long)j * (nx + 1) + i;
            for (long v : {a, a + 1, a + nx + 2, a + nx + 1}) m.elements.push_back(v);
        }
    return m;
}

// the unit cube of n^3 cubes, each of six tetrahedra around its main diagonal
inline TestMesh box(int n, double jitter = 0.0) {
    TestMesh m;
    m.dim = 3;
    m.nodes = (long)(n + 1) * (n + 1) * (n + 1);
    auto id = [&](int i, int j, int k) { return ((long)k * (n + 1) + j) * (n + 1) + i; };
    for (int k = 0; k <= n; k++)
        for (int j = 0; j <= n; j++)
            for (int i = 0; i <= n; i++) {
                const bool inside = i > 0 && i < n && j > 0 && j < n && k > 0 && k < n;
                const double s = inside ? jitter * std::sin(1.3 * i + 2.1 * j + 0.7 * k) : 0.0;
                m.x.push_back((i + s) / n);
                m.x.push_back((j - s) / n);
                m.x.push_back((k + 0.5 * s) / n);
            }
    const int axes[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++)
                for (const auto& order : axes) {
                    int p[3] = {i, j, k};
                    m.elements.push_back(id(p[0], p[1], p[2]));
                    for (int step = 0; step < 3; step++) {
                        p[order[step]]++;
                        m.elements.push_back(id(p[0], p[1], p[2]));
                    }
                }
    detail::finish(m);
    return m;
}

}  // namespace cfd::test
