/* instance.h: private to the generic FMI 2.0 Co-Simulation layer (not for units, which see unit.h).
 *
 * The layer is three files that share the structs below:
 *   fmi2_cosim.c  the FMI entry points and the call-sequence state machine (FMI 2.0, section 4.2.4)
 *   variables.c   the variable table (UnitBuilder, unit_add_*), loading a unit, aeroarma_describe
 *   fmu_state.c   the FMU state: get/set/free, serialize/deserialize
 */
#ifndef AEROARMA_INSTANCE_H
#define AEROARMA_INSTANCE_H

#include <stddef.h>
#include <stdint.h>

#include "unit.h"

/* The states of the CS state machine, one bit each so that an entry point lists where it may be called. */
typedef enum {
    PHASE_INSTANTIATED = 1 << 0,
    PHASE_INITIALIZATION = 1 << 1,
    PHASE_STEP_COMPLETE = 1 << 2,
    PHASE_STEP_FAILED = 1 << 3,
    PHASE_TERMINATED = 1 << 4,
    PHASE_ERROR = 1 << 5,
    PHASE_FATAL = 1 << 6
} Phase;

#define ANY_PHASE 0x7f
#define PHASES_GET (PHASE_INITIALIZATION | PHASE_STEP_COMPLETE | PHASE_STEP_FAILED | PHASE_TERMINATED | PHASE_ERROR)
#define PHASES_SET (PHASE_INSTANTIATED | PHASE_INITIALIZATION | PHASE_STEP_COMPLETE)
#define PHASES_STATE (PHASE_INSTANTIATED | PHASE_INITIALIZATION | PHASE_STEP_COMPLETE | PHASE_STEP_FAILED | \
                      PHASE_TERMINATED | PHASE_ERROR)

/* The variable table a unit declares into while it loads (unit.h keeps it opaque). */
struct UnitBuilder {
    Variable *variables;
    size_t n_variables, capacity;
    size_t n_internal;
    const Logger *log;
};

/* Everything that changes while the instance runs: copied whole by fmi2GetFMUstate. */
typedef struct {
    double *values;
    double *internal;
    double start_time, step_size;
    int64_t step_count;
    int outputs_valid;
    int needs_initialize; /* a variable changed in initialization mode: outputs need initialize() first */
    int phase;
} Snapshot;

typedef struct {
    Logger log;
    char instance_name[256];
    char last_error[1024];
    UnitBuilder builder; /* the variable table */
    void *unit;          /* the unit's loaded data */
    Snapshot now;
    double stop_time;
    int stop_time_defined;
} Instance;

/* fmi2_cosim.c: the call-sequence check every entry point starts with. Logs the call (logCalls);
   0, with the function and the current state logged as an error, if it may not be called now. */
int instance_allowed(Instance *inst, const char *function, int phases);

/* variables.c: read resources/<identifier>.dat under `resource_dir`, check its identifier and (unless
   NULL) its GUID, and have the unit load it, declaring its variables into `builder`. Returns the
   unit's data or NULL (logged). Shared by fmi2Instantiate and aeroarma_describe. */
void *unit_load(UnitBuilder *builder, const char *resource_dir, const char *guid, const Logger *log);
/* The variable table's memory (the builder itself belongs to the caller). */
void unit_builder_free(UnitBuilder *builder);

#endif
