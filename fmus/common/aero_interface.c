/* aero_interface.c: the shared variables of the aerodynamic units (aero_interface.h). */
#include <math.h>

#include "aero_interface.h"

int aero_interface_declare(UnitBuilder *b, size_t n, double rho_start, AeroInterface *out) {
    const double inf = HUGE_VAL;
    AeroInterface a;
    a.n = (int)n;
    a.q = unit_add_real_array(b, "q", n, CAUSALITY_INPUT, VARIABILITY_CONTINUOUS, 0.0, -inf, inf);
    a.qdot = unit_add_real_array(b, "qdot", n, CAUSALITY_INPUT, VARIABILITY_CONTINUOUS, 0.0, -inf, inf);
    a.fa = unit_add_real_array(b, "fa", n, CAUSALITY_OUTPUT, VARIABILITY_CONTINUOUS, 0.0, -inf, inf);
    a.rho = unit_add_real(b, "rho", CAUSALITY_PARAMETER, VARIABILITY_TUNABLE, rho_start, 0.0, inf);
    if (a.q < 0 || a.qdot < 0 || a.fa < 0 || a.rho < 0) return -1;
    *out = a;
    return 0;
}

static int element(int first, int n, int vr) { return vr >= first && vr < first + n ? vr - first : -1; }

int aero_q_index(const AeroInterface *a, int vr) { return element(a->q, a->n, vr); }
int aero_qdot_index(const AeroInterface *a, int vr) { return element(a->qdot, a->n, vr); }
int aero_fa_index(const AeroInterface *a, int vr) { return element(a->fa, a->n, vr); }

int aero_is_input(const AeroInterface *a, int input_vr, int on) {
    return ((on & AERO_ON_Q) && aero_q_index(a, input_vr) >= 0) ||
           ((on & AERO_ON_QDOT) && aero_qdot_index(a, input_vr) >= 0);
}

int aero_depends(const AeroInterface *a, int output_vr, int input_vr, int on) {
    return aero_fa_index(a, output_vr) >= 0 && aero_is_input(a, input_vr, on);
}

int aero_depends_pattern(const AeroInterface *a, int output_vr, int input_vr, const double *dfa_dq,
                         const double *dfa_dqdot) {
    const int k = aero_fa_index(a, output_vr);
    int j;
    if (k < 0) return 0;
    if (dfa_dq && (j = aero_q_index(a, input_vr)) >= 0) return dfa_dq[k + (size_t)a->n * j] != 0.0;
    if (dfa_dqdot && (j = aero_qdot_index(a, input_vr)) >= 0) return dfa_dqdot[k + (size_t)a->n * j] != 0.0;
    return 0;
}
