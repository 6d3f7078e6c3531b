// time_derivative.hpp: the physical time derivative of dual time stepping as a node term,
// V_i (c0 q + c1 q_n + c2 q_nm1) / dt (BDF1: 1, -1, 0; BDF2: 3/2, -2, 1/2), and its part of the
// implicit operator's diagonal, c0 V_i / dt. Off (dt = 0) for a steady residual. On a moving mesh the
// derivative is of V q, (c0 V q + c1 V_n q_n + c2 V_nm1 q_nm1) / dt, with the volumes of each time
// level (set_level_volumes): V the mesh's now.
#pragma once

#include <vector>

#include "residual.hpp"

namespace cfd {

template <int D, int V>
class TimeDerivative final : public Term<D, V> {
  public:
    // dt = 0 turns the term off; the levels are copied (size values each)
    void set(double dt, const double* c, const double* q_n, const double* q_nm1, size_t size) {
        time_step_ = dt;
        if (dt == 0.0) {
            levels_.clear();
            return;
        }
        levels_.resize(size);
        for (int k = 0; k < 3; k++) coefficients_[k] = c[k];
        if (!ratio_n_.empty()) {  // a moving mesh: the old levels' volumes relative to the new
            for (size_t i = 0; i < size; i++)
                levels_[i] = c[1] * ratio_n_[i / V] * q_n[i] + (c[2] != 0.0 ? c[2] * ratio_nm1_[i / V] * q_nm1[i] : 0.0);
            return;
        }
        for (size_t i = 0; i < size; i++)  // the old levels enter only through c1 q_n + c2 q_nm1
            levels_[i] = c[1] * q_n[i] + (c[2] != 0.0 ? c[2] * q_nm1[i] : 0.0);
    }
    // A moving mesh: the dual volumes now (the new level's) and at the two levels before, read by the
    // next set; nullptr for volume_n goes back to a mesh at rest.
    void set_level_volumes(const std::vector<double>& volume, const double* volume_n, const double* volume_nm1) {
        if (!volume_n) {
            ratio_n_.clear(), ratio_nm1_.clear();
            return;
        }
        ratio_n_.resize(volume.size()), ratio_nm1_.resize(volume.size());
        for (size_t i = 0; i < volume.size(); i++)
            ratio_n_[i] = volume_n[i] / volume[i], ratio_nm1_[i] = volume_nm1[i] / volume[i];
    }
    bool active() const { return time_step_ > 0.0; }
    // c0 V / dt for a cell of volume `volume`, 0 when off
    double diagonal(double volume) const { return time_step_ > 0.0 ? coefficients_[0] * volume / time_step_ : 0.0; }

    void add_node_residual(const Flow<D, V>& flow, double* residual) const override {
        if (!(time_step_ > 0.0)) return;
        const long n = flow.mesh.n_nodes;
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; i++) {
            const double scale = flow.mesh.volume[i] / time_step_;
            for (int v = 0; v < V; v++)
                residual[V * i + v] += scale * (coefficients_[0] * flow.q[V * i + v] + levels_[V * i + v]);
        }
    }
    size_t memory_bytes() const override {
        return (levels_.capacity() + ratio_n_.capacity() + ratio_nm1_.capacity()) * sizeof(double);
    }

  private:
    double time_step_ = 0.0;  // the physical step (0: steady)
    double coefficients_[3] = {1.0, -1.0, 0.0};
    std::vector<double> levels_;  // c1 q_n + c2 q_nm1 (each times its volume over the new, when moving)
    std::vector<double> ratio_n_, ratio_nm1_;  // per node V_n / V and V_nm1 / V; empty: at rest
};

}  // namespace cfd
