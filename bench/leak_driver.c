/* A C master for leak checking (bench/leak_check.sh): loads one unit library, then runs
 *   1000 cycles of instantiate / setup / initialize / 100 steps / get and set FMU state / serialize /
 *   terminate / free, and 8 live instances with different rho stepped together,
 *   then (with REAL_VRS SEQUENCES SEED) SEQUENCES fuzzed call sequences: the call patterns of
 *   tests/fmi_fuzzing.py (set and get of any variable with NaN, inf, 1e308 and denormals, doStep with
 *   odd sizes and points, reset, terminate, FMU states with flipped bytes, a state of another unit's
 *   library FOREIGN_LIBRARY in memory and serialized), checking that no call crashes, that every
 *   status of fmi2Discard or worse was logged, that fmi2GetReal never returns fmi2OK with a non-finite
 *   value and that every altered or foreign state is refused,
 * with the FMI memory callbacks on malloc, so valgrind (or AddressSanitizer) sees every byte.
 * usage: leak_driver LIBRARY RESOURCE_URI GUID N_INPUTS [REAL_VRS SEQUENCES SEED
 *                    [FOREIGN_LIBRARY FOREIGN_URI FOREIGN_GUID]] */
#include <dlfcn.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

static long errors_logged = 0; /* every error message the units sent */
static int quiet = 0;           /* the fuzzed sequences' many refusals are counted, not printed */

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env, (void)category;
    if (status >= fmi2Discard) errors_logged++;
    if (status >= fmi2Error && !quiet) fprintf(stderr, "%s: %s\n", name, message);
}

#define LOAD(name) name##TYPE *name = (name##TYPE *)dlsym(lib, #name)


/* ---- the fuzzed call sequences ------------------------------------------------------------------------ */

typedef struct {
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2DoStepTYPE *DoStep;
    fmi2SetRealTYPE *SetReal;
    fmi2GetRealTYPE *GetReal;
    fmi2SetIntegerTYPE *SetInteger;
    fmi2TerminateTYPE *Terminate;
    fmi2ResetTYPE *Reset;
    fmi2GetFMUstateTYPE *GetFMUstate;
    fmi2SetFMUstateTYPE *SetFMUstate;
    fmi2FreeFMUstateTYPE *FreeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *SerializedFMUstateSize;
    fmi2SerializeFMUstateTYPE *SerializeFMUstate;
    fmi2DeSerializeFMUstateTYPE *DeSerializeFMUstate;
    fmi2GetRealStatusTYPE *GetRealStatus;
} Api;

static int load_api(void *lib, Api *a) {
#define API(field) if (!(a->field = (fmi2##field##TYPE *)dlsym(lib, "fmi2" #field))) return -1
    API(Instantiate); API(FreeInstance); API(SetupExperiment); API(EnterInitializationMode);
    API(ExitInitializationMode); API(DoStep); API(SetReal); API(GetReal); API(SetInteger); API(Terminate);
    API(Reset); API(GetFMUstate); API(SetFMUstate); API(FreeFMUstate); API(SerializedFMUstateSize);
    API(SerializeFMUstate); API(DeSerializeFMUstate); API(GetRealStatus);
#undef API
    return 0;
}

static uint64_t rng_state;
static uint64_t next_random(void) { /* xorshift64*: the same sequences for the same seed */
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 0x2545F4914F6CDD1Dull;
}
static unsigned pick(unsigned n) { return (unsigned)(next_random() % n); }

static double special_value(void) {
    static const double values[] = {0.0, -0.0, 1.0, -1.0, 1e-3, 0.5, 100.0, 1e154, 1e200, 1e300, 1e308, -1e308,
                                    1.7976931348623157e308, 2.2250738585072014e-308, 1e-310, 5e-324, -5e-324,
                                    1e-300, NAN, -NAN, INFINITY, -INFINITY};
    if (pick(4) == 0) { /* any bit pattern: NaNs with payloads, denormals, anything */
        uint64_t bits = next_random();
        double x;
        memcpy(&x, &bits, sizeof x);
        return x;
    }
    return values[pick(sizeof values / sizeof *values)];
}

static double step_size(double dt) {
    static const double factors[] = {1.0, 1.0, 1.0, 1.0, 1.0 + 1e-12, 2.0, 0.5, 1e3, 0.0, -1.0};
    static const double absolute[] = {NAN, INFINITY, -INFINITY, 1e300, 1e308, 5e-324, 1e-300, 1e-12};
    if (pick(3)) return dt * factors[pick(sizeof factors / sizeof *factors)];
    return absolute[pick(sizeof absolute / sizeof *absolute)];
}

typedef struct {
    long calls, values_set, refused, flipped, foreign, failures;
} FuzzStats;

/* One call's status: counted, and a status of fmi2Discard or worse must have been logged. */
static int checked(FuzzStats *st, long before, int status, const char *call) {
    st->calls++;
    if (status >= fmi2Discard) {
        st->refused++;
        if (errors_logged == before) {
            fprintf(stderr, "FUZZ FAILURE: %s returned %d without logging an error\n", call, status);
            st->failures++;
        }
    }
    return status;
}
#define CALL(expr) (logged = errors_logged, checked(st, logged, (expr), #expr))

static int fuzz_sequence(const Api *a, const char *uri, const char *guid, const fmi2ValueReference *reals,
                         int n_reals, fmi2FMUstate foreign,
                         const unsigned char *foreign_blob, size_t foreign_size, fmi2CallbackFunctions *callbacks,
                         FuzzStats *st) {
    fmi2Component c = a->Instantiate("fuzz", fmi2CoSimulation, guid, uri, callbacks, 0, 0);
    fmi2FMUstate states[3] = {NULL, NULL, NULL};
    const double dt = 1e-3;
    long logged;
    int status, op, length = 10 + (int)pick(60), i;
    if (!c) return -1;
    if (pick(4)) { /* mostly a valid start */
        CALL(a->SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0));
        CALL(a->EnterInitializationMode(c));
        if (pick(3)) CALL(a->ExitInitializationMode(c));
    }
    for (op = 0; op < length; op++) {
        /* mostly a Real variable; sometimes any reference, known or not, of any type */
        fmi2ValueReference vr = pick(8) ? reals[pick((unsigned)n_reals)] : (fmi2ValueReference)pick(64);
        double value, t = 0.0;
        int slot = (int)pick(3);
        switch (pick(16)) {
        case 0: CALL(a->SetupExperiment(c, 0, 0.0, pick(2) ? 0.0 : special_value(), 0, 0.0)); break;
        case 1: CALL(a->EnterInitializationMode(c)); break;
        case 2: CALL(a->ExitInitializationMode(c)); break;
        case 3: case 4:
            value = special_value();
            st->values_set++;
            CALL(a->SetReal(c, &vr, 1, &value));
            break;
        case 5: {
            fmi2Integer k = pick(2) ? (fmi2Integer)pick(4) : (fmi2Integer)next_random();
            CALL(a->SetInteger(c, &vr, 1, &k));
            break;
        }
        case 6: case 7: case 8: {
            double h = pick(3) ? step_size(dt) : dt;
            int steps = pick(2) ? 1 : 1 + (int)pick(40);
            for (i = 0; i < steps; i++) {
                int r;
                double y;
                if (a->GetRealStatus(c, fmi2LastSuccessfulTime, &t) != fmi2OK) t = 0.0;
                for (r = 0; r < n_reals; r++)
                    if (CALL(a->GetReal(c, &reals[r], 1, &y)) == fmi2OK && !isfinite(y)) {
                        fprintf(stderr, "FUZZ FAILURE: fmi2GetReal(vr %u) returned fmi2OK with %g\n", reals[r], y);
                        st->failures++;
                    }
                if (CALL(a->DoStep(c, pick(8) ? t : t + 0.5 * dt, h, 1)) != fmi2OK) break;
            }
            break;
        }
        case 9: CALL(a->Reset(c)); break;
        case 10: CALL(a->Terminate(c)); break;
        case 11: CALL(a->GetFMUstate(c, &states[slot])); break;
        case 12:
            if (states[slot]) CALL(a->SetFMUstate(c, states[slot]));
            break;
        case 13:
            if (states[slot]) CALL(a->FreeFMUstate(c, &states[slot]));
            break;
        case 14: { /* serialize, alter one byte (or not), deserialize */
            size_t size;
            unsigned char *bytes;
            fmi2FMUstate restored = NULL;
            unsigned mask = pick(4) ? 1u + pick(255) : 0u;
            if (!states[slot] && CALL(a->GetFMUstate(c, &states[slot])) != fmi2OK) break;
            if (CALL(a->SerializedFMUstateSize(c, states[slot], &size)) != fmi2OK) break;
            bytes = (unsigned char *)malloc(size);
            if (CALL(a->SerializeFMUstate(c, states[slot], (fmi2Byte *)bytes, size)) == fmi2OK) {
                size_t position = pick((unsigned)size);
                bytes[position] ^= (unsigned char)mask;
                if (mask) st->flipped++;
                status = CALL(a->DeSerializeFMUstate(c, (fmi2Byte *)bytes, size, &restored));
                if ((status == fmi2OK) != (mask == 0)) {
                    fprintf(stderr, "FUZZ FAILURE: a state with byte %zu ^ 0x%02x %s\n", position, mask,
                            mask ? "was accepted" : "(unaltered) was refused");
                    st->failures++;
                }
                if (restored) {
                    CALL(a->SetFMUstate(c, restored));
                    CALL(a->FreeFMUstate(c, &restored));
                }
            }
            free(bytes);
            break;
        }
        case 15:
            if (foreign) { /* another unit's state, in memory and serialized */
                fmi2FMUstate restored = NULL;
                st->foreign += 2;
                if (CALL(a->SetFMUstate(c, foreign)) == fmi2OK ||
                    CALL(a->DeSerializeFMUstate(c, (const fmi2Byte *)foreign_blob, foreign_size, &restored)) ==
                        fmi2OK) {
                    fprintf(stderr, "FUZZ FAILURE: a state of another unit was accepted\n");
                    st->failures++;
                    if (restored) a->FreeFMUstate(c, &restored);
                }
            }
            break;
        }
    }
    for (i = 0; i < 3; i++)
        if (states[i]) CALL(a->FreeFMUstate(c, &states[i]));
    a->FreeInstance(c);
    return 0;
}

/* SEQUENCES fuzzed sequences on the unit; prints the figures; the number of failures. */
static long fuzz(void *lib, const char *uri, const char *guid, const char *real_vrs, long sequences, uint64_t seed,
                 const char *foreign_library, const char *foreign_uri, const char *foreign_guid) {
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    Api a, f;
    FuzzStats st = {0, 0, 0, 0, 0, 0};
    void *other = NULL;
    fmi2Component fc = NULL;
    fmi2FMUstate foreign = NULL;
    unsigned char *blob = NULL;
    size_t blob_size = 0;
    fmi2ValueReference reals[4096];
    int n_reals = 0;
    const char *p = real_vrs;
    long s;
    if (load_api(lib, &a) != 0) return 1;
    while (*p && n_reals < 4096) { /* "0,1,2,..." */
        char *end;
        reals[n_reals++] = (fmi2ValueReference)strtoul(p, &end, 10);
        p = *end == ',' ? end + 1 : end + strlen(end);
    }
    if (n_reals == 0) return 1;
    if (foreign_library) { /* a state of another unit, from its own library */
        if (!(other = dlopen(foreign_library, RTLD_NOW | RTLD_LOCAL)) || load_api(other, &f) != 0 ||
            !(fc = f.Instantiate("foreign", fmi2CoSimulation, foreign_guid, foreign_uri, &callbacks, 0, 0)) ||
            f.SetupExperiment(fc, 0, 0, 0, 0, 0) || f.EnterInitializationMode(fc) || f.ExitInitializationMode(fc) ||
            f.GetFMUstate(fc, &foreign) || f.SerializedFMUstateSize(fc, foreign, &blob_size) ||
            !(blob = (unsigned char *)malloc(blob_size)) ||
            f.SerializeFMUstate(fc, foreign, (fmi2Byte *)blob, blob_size)) {
            fprintf(stderr, "cannot make a state of %s\n", foreign_library);
            return 1;
        }
    }
    rng_state = seed ? seed : 1;
    quiet = 1;
    for (s = 0; s < sequences; s++)
        if (fuzz_sequence(&a, uri, guid, reals, n_reals, foreign, blob, blob_size, &callbacks, &st) != 0) {
            fprintf(stderr, "FUZZ FAILURE: fmi2Instantiate failed\n");
            st.failures++;
        }
    quiet = 0;
    if (fc) {
        f.FreeFMUstate(fc, &foreign);
        f.FreeInstance(fc);
    }
    free(blob);
    if (other) dlclose(other);
    printf("fuzz: %ld sequences, %ld calls, %ld values set, %ld refused, %ld flipped states, %ld foreign states, "
           "%ld failures\n", sequences, st.calls, st.values_set, st.refused, st.flipped, st.foreign, st.failures);
    return st.failures;
}

int main(int argc, char **argv) {
    void *lib;
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    int n, cycle, i, k, failures = 0;
    if (argc != 5 && argc != 8 && argc != 11) {
        fprintf(stderr, "usage: %s LIBRARY RESOURCE_URI GUID N_INPUTS [REAL_VRS SEQUENCES SEED "
                "[FOREIGN_LIBRARY FOREIGN_URI FOREIGN_GUID]]\n", argv[0]);
        return 2;
    }
    n = atoi(argv[4]);
    if (!(lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL))) {
        fprintf(stderr, "%s\n", dlerror());
        return 2;
    }
    LOAD(fmi2Instantiate); LOAD(fmi2FreeInstance); LOAD(fmi2SetupExperiment); LOAD(fmi2EnterInitializationMode);
    LOAD(fmi2ExitInitializationMode); LOAD(fmi2DoStep); LOAD(fmi2SetReal); LOAD(fmi2GetReal); LOAD(fmi2Terminate);
    LOAD(fmi2GetFMUstate); LOAD(fmi2SetFMUstate); LOAD(fmi2FreeFMUstate); LOAD(fmi2SerializedFMUstateSize);
    LOAD(fmi2SerializeFMUstate); LOAD(fmi2DeSerializeFMUstate); LOAD(fmi2Reset);

    for (cycle = 0; cycle < 1000; cycle++) {
        fmi2Component c = fmi2Instantiate("leak", fmi2CoSimulation, argv[3], argv[2], &callbacks, 0, 0);
        fmi2FMUstate state = NULL, restored = NULL;
        size_t size;
        char *bytes;
        fmi2ValueReference vr = 0;
        double value = 1e-3, out;
        if (!c) return 1;
        failures += fmi2SetupExperiment(c, 0, 0, 0, 0, 0) != fmi2OK;
        failures += fmi2EnterInitializationMode(c) != fmi2OK;
        failures += fmi2ExitInitializationMode(c) != fmi2OK;
        for (k = 0; k < 100; k++) {
            failures += fmi2SetReal(c, &vr, 1, &value) != fmi2OK;
            failures += fmi2DoStep(c, k * 1e-3, 1e-3, 1) != fmi2OK;
            if (k == 50) failures += fmi2GetFMUstate(c, &state) != fmi2OK;
        }
        failures += fmi2SerializedFMUstateSize(c, state, &size) != fmi2OK;
        bytes = (char *)malloc(size);
        failures += fmi2SerializeFMUstate(c, state, (fmi2Byte *)bytes, size) != fmi2OK;
        failures += fmi2DeSerializeFMUstate(c, (fmi2Byte *)bytes, size, &restored) != fmi2OK;
        failures += fmi2SetFMUstate(c, restored) != fmi2OK;
        failures += fmi2DoStep(c, 51e-3, 1e-3, 1) != fmi2OK;
        /* error paths must not leak either */
        failures += fmi2DoStep(c, 5.0, 1e-3, 1) != fmi2Error;
        vr = 100000;
        failures += fmi2GetReal(c, &vr, 1, &out) != fmi2Error;
        failures += fmi2Terminate(c) != fmi2Error; /* refused in the error state (FMI 2.0, 2.1.3) */
        failures += fmi2Reset(c) != fmi2OK;
        fmi2FreeFMUstate(c, &state);
        fmi2FreeFMUstate(c, &restored);
        free(bytes);
        fmi2FreeInstance(c);
        /* a failed instantiate (bad GUID) frees what it allocated */
        if (fmi2Instantiate("bad", fmi2CoSimulation, "{bad}", argv[2], &callbacks, 0, 0)) failures++;
    }
    {
        fmi2Component c[8];
        for (i = 0; i < 8; i++) {
            c[i] = fmi2Instantiate("many", fmi2CoSimulation, argv[3], argv[2], &callbacks, 0, 0);
            if (!c[i]) return 1;
            fmi2SetupExperiment(c[i], 0, 0, 0, 0, 0);
            fmi2EnterInitializationMode(c[i]);
            fmi2ExitInitializationMode(c[i]);
        }
        for (k = 0; k < 100; k++)
            for (i = 0; i < 8; i++) failures += fmi2DoStep(c[i], k * 1e-3, 1e-3, 1) != fmi2OK;
        for (i = 0; i < 8; i++) fmi2FreeInstance(c[i]);
    }
    (void)n;
    printf("%s: %d unexpected statuses\n", argv[1], failures);
    if (argc >= 8 && fuzz(lib, argv[2], argv[3], argv[5], atol(argv[6]), strtoull(argv[7], NULL, 10),
                          argc == 11 ? argv[8] : NULL, argc == 11 ? argv[9] : NULL, argc == 11 ? argv[10] : NULL))
        failures++;
    dlclose(lib);
    return failures != 0;
}
