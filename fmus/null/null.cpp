// null.fmu: a unit that does no work, with the variables of the structure unit (role 0: inputs f[i],
// outputs q[i], qdot[i]) or of an aerodynamic unit (role 1: inputs q[i], qdot[i], output fa[i], rho).
// It is the floor of the master-overhead benchmark (bench/master_overhead.py): the cost of the FMI
// calls themselves, through the same generic layer, with nothing computed.
#include <cmath>
#include <new>

#include "aero_interface.h"
#include "unit.h"

namespace {

struct Null {
    int n = 0, role = 0;
    AeroInterface aero{};  // role 1
};

void* load(UnitBuilder* b, const DataFile* data, const Logger* log) {
    long n, role;
    if (data_file_integer(data, "N", 1, 10000, &n, log) != 0 || data_file_integer(data, "role", 0, 1, &role, log) != 0)
        return nullptr;
    Null* self = new (std::nothrow) Null;
    if (!self) return nullptr;
    self->n = (int)n;
    self->role = (int)role;
    const double inf = HUGE_VAL;
    int ok;
    if (role == 0) {
        ok = unit_add_real_array(b, "f", n, CAUSALITY_INPUT, VARIABILITY_CONTINUOUS, 0, -inf, inf) >= 0;
        ok = ok && unit_add_real_array(b, "q", n, CAUSALITY_OUTPUT, VARIABILITY_CONTINUOUS, 0, -inf, inf) >= 0;
        ok = ok && unit_add_real_array(b, "qdot", n, CAUSALITY_OUTPUT, VARIABILITY_CONTINUOUS, 0, -inf, inf) >= 0;
    } else {
        ok = aero_interface_declare(b, n, 1.0, &self->aero) == 0;
    }
    if (!ok) {
        delete self;
        return nullptr;
    }
    unit_set_internal_size(b, 0);
    return self;
}

void unload(void* self) { delete static_cast<Null*>(self); }
int initialize(void*, UnitState*, const Logger*) { return 0; }
int compute_outputs(void*, UnitState*, const Logger*) { return 0; }
int do_step(void*, UnitState*, double, const Logger*) { return 0; }
int depends(const void* p, int output_vr, int input_vr) {
    const auto* self = static_cast<const Null*>(p);
    return self->role == 1 && aero_depends(&self->aero, output_vr, input_vr, AERO_ON_Q | AERO_ON_QDOT);
}

}  // namespace

extern "C" const UnitApi unit_api = {"null", load, unload, initialize, compute_outputs, do_step, depends};
