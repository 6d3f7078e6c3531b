// modal_structure.hpp: the modal structure M q'' + C q' + K q = P f + Bc u as an exact discrete state
// space with its actuators, shared by structure.fmu (fmus/structure/structure.cpp) and aeroelastic.fmu
// (fmus/aeroelastic/aeroelastic.cpp), so that both step the structure with the same code.
//
// The structure keeps its state in a block of the unit's internal state (unit.h), laid out as
//
//     [ x_s = [q; qdot] (2n) | f(k-1) (n) | h_prev | has_history | stroke steps | rate steps | at a stop ]
//
// Over a step of length h from t_k the force is f(k) (zero-order hold) or the line through f(k-1) and
// f(k) (first-order hold; at the first step, with no history, f(0) held); the commands u are held over
// the step, clipped to the actuators' strokes, and after the step the actuators' rates and positions
// are clipped to their limits (a hit logged the first time, counted per step). The discretization is
// structure_core's (one matrix exponential of the augmented system), cached for the step size in use.
#pragma once

#include <cstddef>

#include <Eigen/Dense>

#include "modal_discretization.hpp"
#include "unit.h"

namespace aeroarma {

class ModalStructure {
public:
    int n = 0, nc = 0;                  // coordinates, commanded coordinates
    int hold = 2;                        // the start value of the parameter hold: 1 zoh, 2 foh
    Eigen::MatrixXd M, C, K, P, Bc;      // P: which coordinates take the force; Bc: the command input
    Eigen::VectorXi commanded;           // 0-based coordinate driven by command j
    Eigen::VectorXd stroke, rate_limit;  // of each actuator

    // `who` names the unit in messages ("structure", "aeroelastic").
    explicit ModalStructure(const char* who) : who_(who) {}

    // Read the records N, M, C, K, hold, nc, force_input and (nc >= 1) command_input, commanded, stroke,
    // rate_limit from a unit's data file; false (logged) on any problem.
    bool read(const DataFile* data, const Logger* log);

    // Declare the outputs q[1..n], qdot[1..n] (consecutive, from `vr_q`), and the parameters
    // q0[1..n], qdot0[1..n] (from `vr_q0`) and hold (the Enumeration Hold). 0, or -1 (logged).
    int declare_state(UnitBuilder* b, int& vr_q) const;
    int declare_parameters(UnitBuilder* b, int& vr_q0, int& vr_hold) const;

    // Doubles of the structure's block of the internal state, and their names for the generic
    // layer's checks (from index `first` of the unit's internal state); 0 or -1 (logged).
    std::size_t internal_size() const { return 3 * (std::size_t)n + 5; }
    int name_internal(UnitBuilder* b, std::size_t first) const;

    // With actuators (nc >= 1), declare the inputs delta_cmd[1..nc] and the Integer outputs
    // stroke_limit_steps and rate_limit_steps (their value references into `vr_command`, `vr_counters`:
    // the two are consecutive). 0, or -1 (logged by the builder); nothing without actuators.
    int declare_actuators(UnitBuilder* b, int& vr_command, int& vr_counters) const;
    // The counters' outputs (at `vr_counters` of the unit's values) from the block.
    void counters(const double* block, double* values, int vr_counters) const;

    // The state at rest at [q0; qdot0] (2n consecutive values), with no force history and no limit hit;
    // M must be invertible (checked here, with a clear message). 0, or -1 (logged).
    int initialize(double* block, const double* q0_qdot0, const Logger* log) const;

    // Advance the block from t by h under the force f(k) (n values) and the commands u(k) (nc values;
    // NULL with nc = 0), with the first-order hold if `first_order`. 0, or -1 (logged) if the step
    // cannot be discretized.
    int step(double* block, const double* f, const double* command, bool first_order, double t, double h,
             const Logger* log);

    static const double* state(const double* block) { return block; }  // [q; qdot]

private:
    const char* who_;
    ModalDiscretization discrete_;           // for the step size in use (derived, not state)
    Eigen::VectorXd next_, slope_, command_;  // scratch for the update (no allocation per step)

    bool read_actuators(const DataFile* data, const Logger* log);
    int rediscretize(double t, double h, const Logger* log);
    void clip_command(double* block, const double* u, double t, const Logger* log, bool& clipped);
    void apply_limits(double* block, double t, double h, const Logger* log, bool& stroke_hit);
};

}  // namespace aeroarma
