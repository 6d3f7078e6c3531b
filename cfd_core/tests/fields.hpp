// fields.hpp: a flow's nodal fields for the unit tests of the parts that read them (flow.hpp): a
// state per node, its primitive variables and speed of sound as the solver forms them.
#pragma once

#include <functional>
#include <vector>

#include "flow.hpp"

namespace cfd::test {

template <int D, int V>
struct Fields {
    const DualMesh& mesh;
    EdgeGraph graph;
    Gas gas;
    std::vector<double> q, w, sound, gradient, limiter;

    explicit Fields(const DualMesh& m) : mesh(m), graph(m) {
        q.assign(V * m.n_nodes, 0.0);
        w.assign(V * m.n_nodes, 0.0);
        sound.assign(m.n_nodes, 0.0);
        gradient.assign(V * D * m.n_nodes, 0.0);
        limiter.assign(V * m.n_nodes, 1.0);
    }
    // q from the primitive state at each node's position, w and the speed of sound from q
    void set(const std::function<std::vector<double>(const double* x)>& primitive_at) {
        for (long i = 0; i < mesh.n_nodes; i++) {
            const std::vector<double> wi = primitive_at(&mesh.x[D * i]);
            State<D> euler;
            for (int v = 0; v < D + 2; v++) euler[v] = wi[v];
            const State<D> qi = conservative<D>(euler, gas);
            for (int v = 0; v < D + 2; v++) q[V * i + v] = qi[v];
            for (int v = D + 2; v < V; v++) q[V * i + v] = wi[0] * wi[v];
        }
        update_primitive();
    }
    void update_primitive() {
        for (long i = 0; i < mesh.n_nodes; i++) {
            State<D> qi;
            for (int v = 0; v < D + 2; v++) qi[v] = q[V * i + v];
            const State<D> wi = primitive<D>(qi, gas);
            for (int v = 0; v < D + 2; v++) w[V * i + v] = wi[v];
            for (int v = D + 2; v < V; v++) w[V * i + v] = q[V * i + v] / q[V * i];
            sound[i] = sound_speed<D>(wi, gas);
        }
    }
    Flow<D, V> view() const { return Flow<D, V>{mesh, graph, gas, q, w, sound, gradient, limiter}; }
};

// the free stream of the solver at Mach 0.8 and alpha (degrees) in the x-y (2D) or x-z (3D) plane,
// then `extra` for each further variable
template <int D, int V>
std::vector<double> free_stream(double alpha_deg = 2.0, double extra = 0.5) {
    std::vector<double> w(V, extra);
    for (int a = 0; a < D; a++) w[1 + a] = 0.0;
    w[0] = 1.0;
    w[1] = 0.8 * std::cos(alpha_deg * 3.14159265358979323846 / 180.0);
    w[D] = 0.8 * std::sin(alpha_deg * 3.14159265358979323846 / 180.0);
    w[D + 1] = 1.0 / 1.4;
    return w;
}

}  // namespace cfd::test
