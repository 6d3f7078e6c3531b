// gradients.hpp: nodal gradients of the primitive variables, chosen by name: weighted least squares
// over a node's edges (weights 1 / |x_j - x_i|^2), or Green-Gauss on the median dual (the face value
// the edge's average, the boundary faces the node's own value). Either gives the gradient of every
// variable of w (V per node) as gradient[(V i + v) D + a].
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "edge_graph.hpp"
#include "registry.hpp"

namespace cfd {

template <int D, int V>
class Gradients {
  public:
    virtual ~Gradients() = default;
    virtual void compute(const double* w, double* gradient) const = 0;
    virtual size_t memory_bytes() const = 0;
};

template <int D, int V>
class LeastSquaresGradients final : public Gradients<D, V> {
  public:
    LeastSquaresGradients(const DualMesh& mesh, const EdgeGraph& graph);
    void compute(const double* w, double* gradient) const override;
    size_t memory_bytes() const override;

  private:
    const DualMesh& mesh_;
    const EdgeGraph& graph_;
    std::vector<double> edge_weight_;                      // 1 / |x_j - x_i|^2 per edge
    std::vector<Eigen::Matrix<double, D, D>> inverse_;     // per node, the normal equations' inverse
};

template <int D, int V>
class GreenGaussGradients final : public Gradients<D, V> {
  public:
    GreenGaussGradients(const DualMesh& mesh, const EdgeGraph& graph) : mesh_(mesh), graph_(graph) {}
    void compute(const double* w, double* gradient) const override;
    size_t memory_bytes() const override { return 0; }

  private:
    const DualMesh& mesh_;
    const EdgeGraph& graph_;
};

template <int D, int V>
struct GradientEntry {
    const char* name;
    std::unique_ptr<Gradients<D, V>> (*make)(const DualMesh&, const EdgeGraph&);
};

template <class Method, int D, int V>
std::unique_ptr<Gradients<D, V>> make_gradient_method(const DualMesh& mesh, const EdgeGraph& graph) {
    return std::make_unique<Method>(mesh, graph);
}

// the codes (positions) are the master's GRADIENTS and the FMU data file's `gradient`
template <int D, int V>
const std::array<GradientEntry<D, V>, 2>& gradient_methods() {
    static const std::array<GradientEntry<D, V>, 2> table{{
        {"least_squares", &make_gradient_method<LeastSquaresGradients<D, V>, D, V>},
        {"green_gauss", &make_gradient_method<GreenGaussGradients<D, V>, D, V>},
    }};
    return table;
}

// The method called `name` on this mesh, or nullptr. The mesh and graph must outlive it.
template <int D, int V>
std::unique_ptr<Gradients<D, V>> make_gradients(const std::string& name, const DualMesh& mesh, const EdgeGraph& graph) {
    const GradientEntry<D, V>* entry = find_by_name(gradient_methods<D, V>(), name);
    return entry ? entry->make(mesh, graph) : nullptr;
}

inline std::vector<std::string> gradient_names() { return names_of(gradient_methods<2, 4>()); }

}  // namespace cfd
