#include "mesh_modes.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dual_faces.hpp"

namespace cfd {

void MeshModes::positions(const double* q, std::vector<double>& x) const {
    x = x0;
    const long n = nodes;
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; i++)
        for (int m = 0; m < modes; m++) {
            if (q[m] == 0.0) continue;
            for (int a = 0; a < dim; a++) x[dim * i + a] += q[m] * d[((long)modes * i + m) * dim + a];
        }
}

namespace {

enum Role : char { free_node = 0, fixed_node, wall_node };

constexpr double kAlpha = 0.2;  // the near-wall term's reach, as a fraction of the wall's size

}  // namespace

MeshModes interpolate_mesh_modes(const DualMesh& mesh, const std::vector<TagMotion>& tag_motion, int modes,
                                 const double* wall_displacement) {
    const int dim = mesh.dim;
    const long n = mesh.n_nodes, nb = (long)mesh.boundary.size();
    MeshModes out;
    out.dim = dim, out.modes = modes, out.nodes = n;
    out.x0 = mesh.x;
    out.d.assign((size_t)n * modes * dim, 0.0);
    std::vector<char> role(n, free_node);
    std::vector<std::array<double, 3>> plane(n, {0.0, 0.0, 0.0});  // a symmetry node's unit normal
    std::vector<char> on_plane(n, 0);
    for (long k = 0; k < nb; k++) {
        const BoundaryNode& b = mesh.boundary[k];
        const TagMotion motion = tag_motion.at(b.tag);
        const long i = b.node;
        if (motion == TagMotion::moves) {
            role[i] = wall_node;
            for (int m = 0; m < modes; m++)
                for (int a = 0; a < dim; a++)
                    out.d[((long)modes * i + m) * dim + a] = wall_displacement[((long)modes * k + m) * dim + a];
        } else if (motion == TagMotion::fixed) {
            if (role[i] != wall_node) role[i] = fixed_node;
        } else {
            const double area = std::sqrt(dual::dotp(b.normal, b.normal));
            if (!(area > 0.0))
                throw std::invalid_argument("mesh motion: the sliding boundary entry " + std::to_string(k) + " (node " +
                                            std::to_string(i) + ") has no normal to slide along");
            for (int a = 0; a < 3; a++) plane[i][a] = b.normal[a] / area;
            on_plane[i] = 1;
        }
    }
    for (size_t v = 0; v < out.d.size(); v++)
        if (!std::isfinite(out.d[v]))
            throw std::invalid_argument("mesh motion: the wall displacement of node " + std::to_string(v / (modes * dim)) +
                                        ", mode " + std::to_string(v / dim % modes) + " is not finite");
    // the sources: every wall and far-field node, with its share of the boundary's area
    std::vector<long> sources;
    std::vector<double> area(n, 0.0);
    for (const BoundaryNode& b : mesh.boundary)
        if (role[b.node] != free_node) area[b.node] += std::sqrt(dual::dotp(b.normal, b.normal));
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (long i = 0; i < n; i++) {
        if (role[i] == free_node || area[i] == 0.0) continue;
        sources.push_back(i);  // each node once: the loop visits it once
        if (role[i] == wall_node)
            for (int a = 0; a < dim; a++) lo[a] = std::min(lo[a], mesh.x[dim * i + a]), hi[a] = std::max(hi[a], mesh.x[dim * i + a]);
    }
    double size = 0.0;
    for (int a = 0; a < dim; a++) size += hi[a] > lo[a] ? (hi[a] - lo[a]) * (hi[a] - lo[a]) : 0.0;
    size = std::sqrt(size);
    if (!(size > 0.0)) throw std::invalid_argument("mesh motion: no boundary tag moves with the modes");
    const long ns = (long)sources.size(), stride = (long)modes * dim;
#pragma omp parallel for schedule(dynamic, 64)
    for (long i = 0; i < n; i++) {
        if (role[i] != free_node) continue;
        double total = 0.0;
        std::vector<double> moved(stride, 0.0);
        for (long s = 0; s < ns; s++) {
            const long j = sources[s];
            double r2 = 0.0;
            for (int a = 0; a < dim; a++) r2 += (mesh.x[dim * i + a] - mesh.x[dim * j + a]) * (mesh.x[dim * i + a] - mesh.x[dim * j + a]);
            const double ratio = size / std::sqrt(r2), near = kAlpha * ratio;
            const double w = area[j] * (ratio * ratio * ratio + near * near * near * near * near);
            total += w;
            if (role[j] == wall_node)
                for (long v = 0; v < stride; v++) moved[v] += w * out.d[stride * j + v];
        }
        for (long v = 0; v < stride; v++) out.d[stride * i + v] = moved[v] / total;
    }
    for (long i = 0; i < n; i++) {  // a symmetry plane's nodes keep to it
        if (!on_plane[i]) continue;
        for (int m = 0; m < modes; m++) {
            double* d = &out.d[stride * i + (long)m * dim];
            double normal = 0.0;
            for (int a = 0; a < dim; a++) normal += d[a] * plane[i][a];
            for (int a = 0; a < dim; a++) d[a] -= normal * plane[i][a];
        }
    }
    return out;
}

namespace {

// the smallest s in (0, cap] with f(s) = 0 for f(0) > 0, f a polynomial of degree <= 3 given by its
// coefficients; cap if there is none. Between the derivative's roots f is monotone, so the first
// interval whose end is not positive holds the root, found by bisection.
double first_root(const double c[4], double cap) {
    auto f = [&](double s) { return ((c[3] * s + c[2]) * s + c[1]) * s + c[0]; };
    double ends[3];  // the derivative's roots in (0, cap), then cap (in a parallel loop: no allocation)
    int count = 0;
    const double A = 3.0 * c[3], B = 2.0 * c[2], C = c[1];  // f' = A s^2 + B s + C
    if (A != 0.0) {
        const double disc = B * B - 4.0 * A * C;
        if (disc >= 0.0) {
            const double root = std::sqrt(disc), q = -0.5 * (B + (B >= 0 ? root : -root));
            for (double s : {q / A, q != 0.0 ? C / q : 0.0})
                if (s > 0.0 && s < cap) ends[count++] = s;
        }
    } else if (B != 0.0 && -C / B > 0.0 && -C / B < cap) {
        ends[count++] = -C / B;
    }
    std::sort(ends, ends + count);
    ends[count++] = cap;
    double lo = 0.0;
    for (int k = 0; k < count; k++) {
        const double hi = ends[k];
        if (f(hi) <= 0.0) {
            double a = lo, b = hi;
            for (int step = 0; step < 200 && b - a > 1e-15 * b; step++) {
                const double mid = 0.5 * (a + b);
                (f(mid) > 0.0 ? a : b) = mid;
            }
            return a;
        }
        lo = hi;
    }
    return cap;
}

}  // namespace

std::vector<double> amplitude_limits(const DualTopology& t, const MeshModes& modes) {
    const int dim = t.dim, nv = dim + 1, M = modes.modes;
    constexpr double cap = 1e12;  // "no limit": beyond any modal amplitude
    std::vector<double> limit(M, cap);
    const long ne = t.n_elements();
    for (int m = 0; m < M; m++) {
        double smallest = cap;
#pragma omp parallel for schedule(static) reduction(min : smallest)
        for (long e = 0; e < ne; e++) {
            const long* v = &t.elements[nv * e];
            // the measure at s, times the orientation: a polynomial of degree dim, found from its
            // values at s = 0, 1, -1, 2 (exact for a cubic)
            auto measure = [&](double s) {
                dual::Point p[4];
                for (int a = 0; a < nv; a++)
                    for (int k = 0; k < 3; k++)
                        p[a][k] = k < dim ? modes.x0[dim * v[a] + k] + s * modes.d[((long)M * v[a] + m) * dim + k] : 0.0;
                return t.reference_sign * dual::signed_measure(dim, p);
            };
            const double f0 = measure(0.0), f1 = measure(1.0), fm = measure(-1.0), f2 = measure(2.0);
            double c[4];
            c[0] = f0;
            c[2] = 0.5 * (f1 + fm) - f0;
            c[3] = (f2 - 2.0 * f1 + f0 - 2.0 * c[2]) / 6.0;  // f(2) - 2 f(1) + f(0) = 2 c2 + 6 c3
            c[1] = 0.5 * (f1 - fm) - c[3];
            const double back[4] = {c[0], -c[1], c[2], -c[3]};  // f(-s)
            smallest = std::min(smallest, std::min(first_root(c, cap), first_root(back, cap)));
        }
        limit[m] = smallest;
    }
    return limit;
}

}  // namespace cfd
