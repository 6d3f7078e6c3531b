/* aero_interface.h: the variables every aerodynamic unit shares (docs/design.md, "Units and parts" and
 * "FMU conventions"), declared once for arma, piston, cfd and the aero role of null:
 *
 *     q[1..N]     input, continuous      generalized displacements
 *     qdot[1..N]  input, continuous      generalized velocities
 *     fa[1..N]    output, continuous     generalized aerodynamic forces
 *     rho         parameter, tunable     free-stream density, kg/m^3, in [0, inf)
 *
 * in that order, with consecutive value references, so that a master swaps one aerodynamic unit for
 * another by name. The ModelStructure of the interface is the dependence of fa on q and qdot (direct
 * feedthrough); a unit states which with aero_depends or aero_depends_pattern from its depends().
 */
#ifndef AEROARMA_AERO_INTERFACE_H
#define AEROARMA_AERO_INTERFACE_H

#include <stddef.h>

#include "unit.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The value references of the interface's variables: q[i] is q + i - 1 (i = 1..n), and so on. */
typedef struct {
    int n;
    int q, qdot, fa, rho;
} AeroInterface;

/* Which inputs an output depends on, for aero_depends (a bit set). */
enum { AERO_ON_Q = 1 << 0, AERO_ON_QDOT = 1 << 1 };

/* Declare q[1..n], qdot[1..n], fa[1..n] and rho (start rho_start) into `b`, filling `out`. 0 on
   success; -1 (logged by the builder) on failure. */
int aero_interface_declare(UnitBuilder *b, size_t n, double rho_start, AeroInterface *out);

/* The 0-based element index k if `vr` is q[k+1] (qdot[k+1], fa[k+1]), else -1. */
int aero_q_index(const AeroInterface *a, int vr);
int aero_qdot_index(const AeroInterface *a, int vr);
int aero_fa_index(const AeroInterface *a, int vr);

/* 1 if `input_vr` is an element of q (with AERO_ON_Q in `on`) or of qdot (with AERO_ON_QDOT). */
int aero_is_input(const AeroInterface *a, int input_vr, int on);

/* ModelStructure, every fa on every element of q and/or qdot (`on`): 1 if `output_vr` is an element
   of fa and aero_is_input(a, input_vr, on). */
int aero_depends(const AeroInterface *a, int output_vr, int input_vr, int on);

/* ModelStructure from the sparsity of the Jacobians dfa/dq and dfa/dqdot (n x n, column-major, as
   Eigen stores them; NULL for none): fa[k+1] depends on q[j+1] if dfa_dq[k + n j] != 0, on qdot[j+1]
   if dfa_dqdot[k + n j] != 0. */
int aero_depends_pattern(const AeroInterface *a, int output_vr, int input_vr, const double *dfa_dq,
                         const double *dfa_dqdot);

#ifdef __cplusplus
}
#endif
#endif
