/* Bad inputs and random call sequences for the fmpy-free harness (docs/reliability.md): each
   bad fix is rejected with a Warning and valid = false, a long dropout caps the look-ahead,
   wrong calls are errors, a foreign or freed instance is refused, and the outputs stay finite
   whatever the FMU is fed. Meant to run under AddressSanitizer / UndefinedBehaviorSanitizer and
   valgrind (check_memory.sh): nothing here reads memory after giving it back to the allocator. */

#include "harness.h"

#define OUT_SIZE (4 + HARNESS_CELLS)

static int worst(int a, int b) {
    return a > b ? a : b;
}

static int setFix(Harness *h, const double fix[4]) {
    if (h->version == 2) {
        const fmi2ValueReference vr[4] = {vr_y, vr_y + 1, vr_y + 2, vr_y_time};
        return F2(fmi2SetReal)(h->instance, vr, 4, fix);
    } else {
        const fmi3ValueReference vr[2] = {vr_y, vr_y_time};
        return F3(fmi3SetFloat64)(h->instance, vr, 2, fix, 4);
    }
}

static int setReal(Harness *h, unsigned int vr, double value) {
    if (h->version == 2) {
        return F2(fmi2SetReal)(h->instance, &vr, 1, &value);
    }
    return F3(fmi3SetFloat64)(h->instance, &vr, 1, &value, 1);
}

static size_t cellCountOf(Harness *h) {
    fmi3UInt64 size[2] = {30, 30};
    const fmi3ValueReference vr[2] = {vr_M, vr_N};
    if (h->version == 3) {
        F3(fmi3GetUInt64)(h->instance, vr, 2, size, 2);
    }
    return (size_t)(size[0] * size[1]);
}

/* r_hat, T_A and V; checks they are finite (r_hat within +/- 1e6 m) when the call succeeded */
static int getOutputs(Harness *h, double out[OUT_SIZE]) {
    int status;
    size_t cells = cellCountOf(h);
    if (h->version == 2) {
        status = F2(fmi2GetReal)(h->instance, h->outVr, h->nOutVr, out);
    } else {
        const fmi3ValueReference vr[3] = {vr_r_hat, vr_T_A, vr_V};
        CHECK(cells <= HARNESS_CELLS, "%zu cells", cells);
        status = F3(fmi3GetFloat64)(h->instance, vr, 3, out, 4 + cells);
    }
    if (status <= fmi2Warning) {
        for (size_t i = 0; i < 4 + cells; i++) {
            CHECK(isfinite(out[i]), "output %zu is %g", i, out[i]);
        }
        for (size_t i = 0; i < 3; i++) {
            CHECK(fabs(out[i]) <= 1e6, "r_hat[%zu] = %g", i, out[i]);
        }
    }
    CHECK(status >= 0 && status <= fmi2Error, "status %d", status);
    return status;
}

static int getValid(Harness *h, int *valid) {
    const unsigned int vr = vr_valid;
    int status;
    if (h->version == 2) {
        fmi2Boolean value = fmi2False;
        status = F2(fmi2GetBoolean)(h->instance, &vr, 1, &value);
        *valid = value != fmi2False;
    } else {
        fmi3Boolean value = fmi3False;
        status = F3(fmi3GetBoolean)(h->instance, &vr, 1, &value, 1);
        *valid = value;
    }
    return status;
}

static int doStepAt(Harness *h, double t, double dt) {
    if (h->version == 2) {
        return F2(fmi2DoStep)(h->instance, t, dt, fmi2True);
    } else {
        fmi3Boolean event, terminate, early;
        fmi3Float64 last;
        return F3(fmi3DoStep)(h->instance, t, dt, fmi3True, &event, &terminate, &early, &last);
    }
}

/* set the fix, read the outputs and valid, step by 1 ms: the worst status */
static int control(Harness *h, double t, const double fix[4], int *valid) {
    double out[OUT_SIZE];
    int status = setFix(h, fix);
    status = worst(status, getOutputs(h, out));
    status = worst(status, getValid(h, valid));
    return worst(status, doStepAt(h, t, T_STEP));
}

/* fix q of the track replaced by bad variant v during the first half of its period */
static void spoil(double fix[4], int variant, long q) {
    switch (variant) {
        case 0: fix[0] = NAN; break;                              /* NaN in y */
        case 1: fix[2] = -INFINITY; break;                        /* Inf in y */
        case 2: fix[3] = NAN; break;                              /* NaN y_time */
        case 3: fix[3] = (double)(q - 1) * 0.1; break;            /* repeated, other y */
        case 4: fix[3] = (double)(q - 2) * 0.1; break;            /* backwards */
        case 5: fix[3] = (double)q * 0.1 + 0.5; break;            /* in the future */
        case 6: fix[0] += 3e4; break;                             /* outlier */
        case 7: fix[1] = 2e6; break;                              /* out of range */
        case 8: fix[3] = nextafter((double)(q - 1) * 0.1, 1.0); break;   /* 1 ulp later */
        default: break;
    }
}

static void serializeState(Harness *h, void *state, unsigned char **bytes, size_t *size) {
    if (h->version == 2) {
        F2(fmi2SerializedFMUstateSize)(h->instance, state, size);
        *bytes = malloc(*size);
        CHECK(F2(fmi2SerializeFMUstate)(h->instance, state, (fmi2Byte *)*bytes, *size) == 0,
              "serialize");
    } else {
        F3(fmi3SerializedFMUStateSize)(h->instance, state, size);
        *bytes = malloc(*size);
        CHECK(F3(fmi3SerializeFMUState)(h->instance, state, *bytes, *size) == 0, "serialize");
    }
}

static int getState(Harness *h, void **state) {
    return h->version == 2 ? F2(fmi2GetFMUstate)(h->instance, state)
                           : F3(fmi3GetFMUState)(h->instance, state);
}

static int setState(Harness *h, void *state) {
    return h->version == 2 ? F2(fmi2SetFMUstate)(h->instance, state)
                           : F3(fmi3SetFMUState)(h->instance, state);
}

static int freeState(Harness *h, void **state) {
    return h->version == 2 ? F2(fmi2FreeFMUstate)(h->instance, state)
                           : F3(fmi3FreeFMUState)(h->instance, state);
}

static int deserializeState(Harness *h, const unsigned char *bytes, size_t size, void **state) {
    return h->version == 2
        ? F2(fmi2DeSerializeFMUstate)(h->instance, (const fmi2Byte *)bytes, size, state)
        : F3(fmi3DeserializeFMUState)(h->instance, bytes, size, state);
}

static void nullArguments(Harness *h) {
    void *none = NULL;
    if (h->version == 2) {
        CHECK(F2(fmi2GetReal)(h->instance, NULL, 1, NULL) == fmi2Error, "GetReal(NULL)");
        CHECK(F2(fmi2GetReal)(h->instance, NULL, 0, NULL) == fmi2OK, "GetReal(NULL, 0)");
        CHECK(F2(fmi2GetBoolean)(h->instance, NULL, 1, NULL) == fmi2Error, "GetBoolean");
        CHECK(F2(fmi2SetDebugLogging)(h->instance, fmi2True, 1, NULL) == fmi2Error, "Debug");
        CHECK(F2(fmi2GetFMUstate)(h->instance, NULL) == fmi2Error, "GetFMUstate(NULL)");
        CHECK(F2(fmi2SerializedFMUstateSize)(h->instance, NULL, NULL) == fmi2Error, "Size");
        CHECK(F2(fmi2DoStep)(NULL, 0.0, T_STEP, fmi2True) == fmi2Error, "DoStep(NULL)");
        CHECK(F2(fmi2GetRealStatus)(h->instance, fmi2LastSuccessfulTime, NULL) == fmi2Discard,
              "GetRealStatus(NULL)");
    } else {
        CHECK(F3(fmi3GetFloat64)(h->instance, NULL, 1, NULL, 1) == fmi3Error, "GetFloat64");
        CHECK(F3(fmi3GetFloat64)(h->instance, NULL, 0, NULL, 0) == fmi3OK, "GetFloat64(0)");
        CHECK(F3(fmi3GetBoolean)(h->instance, NULL, 1, NULL, 1) == fmi3Error, "GetBoolean");
        CHECK(F3(fmi3DoStep)(h->instance, 0.0, T_STEP, fmi3True, NULL, NULL, NULL, NULL)
              == fmi3Error, "DoStep(NULL outputs)");
        CHECK(F3(fmi3GetFMUState)(h->instance, NULL) == fmi3Error, "GetFMUState(NULL)");
        CHECK(F3(fmi3DoStep)(NULL, 0.0, T_STEP, fmi3True, NULL, NULL, NULL, NULL) == fmi3Error,
              "DoStep(NULL)");
    }
    CHECK(setState(h, NULL) == fmi2Error, "SetFMUState(NULL)");
    CHECK(freeState(h, &none) == fmi2OK, "FreeFMUState(&NULL)");
    CHECK(freeState(h, NULL) == fmi2OK, "FreeFMUState(NULL)");
    CHECK(deserializeState(h, NULL, 0, &none) == fmi2Error, "Deserialize(NULL)");
}

/* flip bits of a serialized state: rejected, or a state whose outputs stay finite */
static void corruptStates(Harness *h, unsigned long seed) {
    void *state = NULL, *restored = NULL;
    unsigned char *bytes;
    size_t size;
    double out[OUT_SIZE];
    int accepted = 0;

    CHECK(getState(h, &state) == 0, "get state");
    serializeState(h, state, &bytes, &size);
    for (int i = 0; i < 200; i++) {
        size_t at;
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        at = (size_t)(seed >> 17) % size;
        unsigned char bit = (unsigned char)(1u << ((seed >> 33) % 8));
        bytes[at] ^= bit;
        if (deserializeState(h, bytes, i % 7 == 0 ? at : size, &restored) == 0) {
            accepted++;
            CHECK(setState(h, restored) == 0, "set an accepted state");
            getOutputs(h, out);
            freeState(h, &restored);
            CHECK(setState(h, state) == 0, "set the saved state");
        }
        bytes[at] ^= bit;
    }
    CHECK(accepted < 200, "every corrupted state was accepted");
    free(bytes);
    freeState(h, &state);
}

/* A UE that really jumps 50 m (outlier_gate 5 m, horizon 0.35 s, t_d_hat 0, a fix every
   100 steps of 1 ms): its fixes at 0.3, 0.4 and 0.5 s are rejected (one Warning each, valid
   false) while the newest accepted fix (0.2 s) is at most horizon old; the look-ahead caps once
   (one more Warning); the fix at 0.6 s, 0.4 s after the newest accepted one, is taken: valid
   again, r_hat at the new position (docs/reliability.md, rule 8). Naive holds every later fix
   too (r_hat = the fix). OPA is checked until the next fix only: its estimate then mixes the
   old track and the new fix (125 m/s), so the fix at 0.7 s is 25 m off its prediction and is
   rejected in turn, as the Python reference does. */
static void reacquireAfterHorizon(Harness *proto, const char *dir, int mode) {
    static const RealParameter reals[] = {{vr_outlier_gate, 5.0}, {vr_horizon, 0.35},
                                          {vr_t_d_hat, 0.0}};
    const long end = mode == 1 ? 1000 : 700;
    Harness run = *proto;
    Harness *h = &run;
    double fix[4], out[OUT_SIZE];
    int valid = 0, warnings = 0;

    CHECK(instantiateWith(h, dir, "jump", mode, NULL, 30, 30, reals, 3), "instantiate");
    for (long k = 0; k < end; k++) {
        long q = k / 100;
        double t = (double)k * T_STEP;
        int status;
        truePosition((double)q * 0.1, fix);
        fix[3] = (double)q * 0.1;
        if (q >= 3) {
            fix[0] += 50.0;                                 /* the real jump, from 0.3 s on */
        }
        status = setFix(h, fix);
        status = worst(status, getOutputs(h, out));
        status = worst(status, getValid(h, &valid));
        if (k < 300 || k >= 600) {
            CHECK(status == fmi2OK && valid, "jump (mode %d), step %ld: status %d, valid %d",
                  mode, k, status, valid);
        } else {
            CHECK(!valid, "jump (mode %d), step %ld: valid while the jump is rejected", mode, k);
            CHECK(k % 100 != 0 || status == fmi2Warning,
                  "jump (mode %d), step %ld: the rejected fix gave status %d", mode, k, status);
            warnings += status == fmi2Warning;
        }
        if ((k >= 600 && mode == 1) || k == 600) {
            CHECK(fabs(out[0] - fix[0]) <= 1e-9 && fabs(out[1] - fix[1]) <= 1e-9
                  && fabs(out[2] - fix[2]) <= 1e-9,
                  "jump (mode %d), step %ld: r_hat (%.17g, %.17g, %.17g) is not the new fix",
                  mode, k, out[0], out[1], out[2]);
        }
        CHECK(doStepAt(h, t, T_STEP) == fmi2OK, "jump (mode %d), doStep %ld", mode, k);
    }
    CHECK(warnings == 4, "jump (mode %d): %d Warnings while rejected, expected 3 fixes + the cap",
          mode, warnings);
    freeInstance(h);
}

void badInputs(Harness *proto, const char *dir) {
    Harness bad = *proto;
    Harness *h = &bad;
    double fix[4], t = 0.0;
    int valid = 0, status, capped = 0;
    long k;

    quiet = 1;
    CHECK(instantiate(h, dir, "bad inputs", 3, NULL, 30, 30), "instantiate");
    for (k = 0; k < 1300; k++) {
        long q = k / 100;
        int variant = (int)q - 2;
        int spoilt = variant >= 0 && variant < 9 && k % 100 < 50;
        t = (double)k * T_STEP;
        truePosition((double)q * 0.1, fix);
        fix[3] = (double)q * 0.1;
        if (spoilt) {
            spoil(fix, variant, q);
        }
        status = control(h, t, fix, &valid);
        CHECK(status == (spoilt && k % 100 == 0 ? fmi2Warning : fmi2OK),
              "step %ld (variant %d): status %d", k, variant, status);
        CHECK(valid == !spoilt, "step %ld (variant %d): valid = %d", k, variant, valid);
    }
    for (; k < 2600; k++) {                         /* fix 12 held: a dropout of 1.4 s */
        t = (double)k * T_STEP;
        status = control(h, t, fix, &valid);
        capped += status == fmi2Warning;
        if (fabs((t - fix[3]) + 0.02 - 1.0) > 1e-9) {
            CHECK(valid == ((t - fix[3]) + 0.02 < 1.0), "dropout, t = %g s: valid = %d", t,
                  valid);
        }
    }
    CHECK(capped == 1, "the horizon warning came %d times", capped);
    t = (double)k * T_STEP;
    CHECK(doStepAt(h, t + 1.0, T_STEP) == fmi2Error, "wrong communication point");
    CHECK(doStepAt(h, t, 0.0) == fmi2Error && doStepAt(h, t, -T_STEP) == fmi2Error
          && doStepAt(h, t, NAN) == fmi2Error && doStepAt(h, t, INFINITY) == fmi2Error,
          "bad step size");
    CHECK(doStepAt(h, t, T_STEP) == fmi2OK, "the right step after errors");
    CHECK(setReal(h, vr_T_M, 0.2) == fmi2Error, "fixed parameter in Step Mode");
    CHECK(setReal(h, vr_t_d_hat, -1.0) == fmi2Error && setReal(h, vr_horizon, 0.0) == fmi2Error
          && setReal(h, vr_outlier_gate, NAN) == fmi2Error, "tunable out of range");
    CHECK(setReal(h, vr_T_A, 1.0) == fmi2Error, "an output set");
    CHECK((h->version == 2 ? F2(fmi2ExitInitializationMode)(h->instance)
                           : F3(fmi3ExitInitializationMode)(h->instance)) == fmi2Error,
          "exitInitializationMode in Step Mode");
    nullArguments(h);
    corruptStates(h, 7);
    freeInstance(h);
    reacquireAfterHorizon(proto, dir, 1);
    reacquireAfterHorizon(proto, dir, 3);
    quiet = 0;
}

/* a value for an input or a parameter: mostly plausible, sometimes hostile */
static double pick(unsigned long *seed, double now) {
    static const double hostile[] = {0.0, -0.0, 1e-3, 0.1, 1.0, -1.0, 50.0, 1e6, 2e6, 1e308,
                                     -1e308, 5e-324, NAN, INFINITY, -INFINITY};
    unsigned long r = (*seed = *seed * 6364136223846793005ULL + 1442695040888963407ULL) >> 33;
    switch (r % 6) {
        case 0: return hostile[(r >> 3) % (sizeof(hostile) / sizeof(hostile[0]))];
        case 1: return now - (double)((r >> 3) % 100) * 1e-3;
        case 2: return now + (double)((r >> 3) % 3) * 1e-3;
        default: return (double)((long)((r >> 3) % 20001) - 10000) * 0.01;
    }
}

static double currentTime(Harness *h) {
    double t = 0.0;
    if (h->version == 2) {
        F2(fmi2GetRealStatus)(h->instance, fmi2LastSuccessfulTime, &t);
    } else {
        const fmi3ValueReference vr = vr_time;
        F3(fmi3GetFloat64)(h->instance, &vr, 1, &t, 1);
    }
    return t;
}

void randomCalls(Harness *proto, const char *dir, long calls, unsigned long seed) {
    Harness fuzz = *proto;
    Harness *h = &fuzz;
    void *saved = NULL, *restored = NULL;
    double out[OUT_SIZE], fix[4];
    unsigned char *bytes;
    size_t size;
    int valid;
    long counts[5] = {0, 0, 0, 0, 0};

    quiet = 1;
    CHECK(instantiate(h, dir, "random calls", 3, NULL, 30, 30), "instantiate");
    for (long i = 0; i < calls; i++) {
        double now = currentTime(h);
        unsigned long r = (seed = seed * 6364136223846793005ULL + 1442695040888963407ULL) >> 33;
        int status = 0;
        switch (r % 16) {
            case 0: case 1: case 2: case 3: case 4:
                truePosition(now, fix);
                fix[3] = now;
                if (r % 3 == 0) {
                    fix[(r >> 8) % 4] = pick(&seed, now);
                }
                status = control(h, now, fix, &valid);
                break;
            case 5: status = doStepAt(h, pick(&seed, now), pick(&seed, 0.0)); break;
            case 6:
                status = setReal(h, (r >> 8) % 2 ? vr_horizon : vr_outlier_gate,
                                 pick(&seed, 1.0));
                break;
            case 7:
                status = setReal(h, (r >> 8) % 2 ? vr_t_d_hat : vr_T_M, pick(&seed, 0.1));
                break;
            case 8:
                if (h->version == 2) {
                    switch ((r >> 8) % 5) {
                        case 0: F2(fmi2SetupExperiment)(h->instance, 0, 0.0, pick(&seed, 0.0), 0,
                                                        0.0); break;
                        case 1: F2(fmi2EnterInitializationMode)(h->instance); break;
                        case 2: F2(fmi2ExitInitializationMode)(h->instance); break;
                        case 3: F2(fmi2Terminate)(h->instance); break;
                        default: if ((r >> 12) % 4 == 0) F2(fmi2Reset)(h->instance); break;
                    }
                } else {
                    switch ((r >> 8) % 5) {
                        case 0: F3(fmi3EnterInitializationMode)(h->instance, 0, 0.0,
                                                                pick(&seed, 0.0), 0, 0.0); break;
                        case 1: F3(fmi3EnterConfigurationMode)(h->instance); break;
                        case 2: F3(fmi3ExitInitializationMode)(h->instance); break;
                        case 3: F3(fmi3Terminate)(h->instance); break;
                        default:
                            F3(fmi3ExitConfigurationMode)(h->instance);
                            if ((r >> 12) % 4 == 0) F3(fmi3Reset)(h->instance);
                            break;
                    }
                }
                break;
            case 9:
                if (saved && (r >> 8) % 2) {
                    setState(h, saved);
                } else {
                    getState(h, &saved);
                }
                break;
            case 10:
                if (getState(h, &restored) == 0) {
                    serializeState(h, restored, &bytes, &size);
                    freeState(h, &restored);
                    bytes[((r >> 8) % size)] ^= (unsigned char)(1u << ((r >> 4) % 8));
                    if (deserializeState(h, bytes, size, &restored) == 0) {
                        setState(h, restored);
                        freeState(h, &restored);
                    }
                    free(bytes);
                }
                break;
            case 11: case 12: status = worst(getOutputs(h, out), getValid(h, &valid)); break;
            case 13:
                if (h->version == 2) {
                    F2(fmi2SetDebugLogging)(h->instance, (r >> 8) % 2, 0, NULL);
                } else {
                    F3(fmi3SetDebugLogging)(h->instance, (r >> 8) % 2, 0, NULL);
                }
                break;
            case 14:
                if (h->version == 3) {
                    const fmi3ValueReference vr[2] = {vr_M, vr_N};
                    const fmi3UInt64 size2[2] = {(r >> 8) % 9, (r >> 12) % 31};
                    F3(fmi3SetUInt64)(h->instance, vr, 2, size2, 2);
                }
                break;
            default: {
                const unsigned int vr = vr_mode;
                if (h->version == 2) {
                    const fmi2Integer mode = (fmi2Integer)((r >> 8) % 9);
                    F2(fmi2SetInteger)(h->instance, &vr, 1, &mode);
                } else {
                    const fmi3Int64 mode = (fmi3Int64)((r >> 8) % 9);
                    F3(fmi3SetInt64)(h->instance, &vr, 1, &mode, 1);
                }
                break;
            }
        }
        CHECK(status >= 0 && status <= fmi2Error, "call %ld: status %d", i, status);
        counts[status >= 0 && status <= 4 ? status : 4]++;
    }
    freeState(h, &saved);
    freeInstance(h);
    quiet = 0;
    printf("random calls: %ld, of them %ld OK, %ld Warning, %ld Error (where counted)\n", calls,
           counts[0], counts[1], counts[3]);
}

/* FMI 2 memory callbacks that keep what the FMU frees until releaseQuarantine(): a freed
   instance can then be handed back to the FMU without a use after free in this process (ASan
   and valgrind stay quiet), and what the FMU wrote into it is still there */
#define QUARANTINE_SIZE 64
static void *quarantine[QUARANTINE_SIZE];
static size_t quarantined = 0;

static void *quarantineCalloc(size_t nobj, size_t size) {
    void *p = calloc(nobj, size);
    allocations += p != NULL;
    return p;
}

static void quarantineFree(void *p) {
    if (!p) {
        return;
    }
    allocations--;
    if (quarantined < QUARANTINE_SIZE) {
        quarantine[quarantined++] = p;
    } else {
        free(p);
    }
}

static void releaseQuarantine(void) {
    while (quarantined > 0) {
        free(quarantine[--quarantined]);
    }
}

/* every call a foreign or freed instance gets is refused (a free: nothing happens) */
static void refusedCalls(Harness *h, void *instance, const char *what) {
    double value = 0.0;
    void *state = NULL;
    const unsigned int vr = vr_t_d_hat;
    if (h->version == 2) {
        fmi2Real t = 0.0;
        F2(fmi2FreeInstance)(instance);
        CHECK(F2(fmi2DoStep)(instance, 0.0, T_STEP, fmi2True) == fmi2Error, "%s: DoStep", what);
        CHECK(F2(fmi2GetReal)(instance, &vr, 1, &value) == fmi2Error, "%s: GetReal", what);
        CHECK(F2(fmi2SetReal)(instance, &vr, 1, &value) == fmi2Error, "%s: SetReal", what);
        CHECK(F2(fmi2Reset)(instance) == fmi2Error, "%s: Reset", what);
        CHECK(F2(fmi2SetDebugLogging)(instance, fmi2True, 0, NULL) == fmi2Error, "%s: Debug",
              what);
        CHECK(F2(fmi2GetFMUstate)(instance, &state) == fmi2Error && !state, "%s: GetFMUstate",
              what);
        CHECK(F2(fmi2GetRealStatus)(instance, fmi2LastSuccessfulTime, &t) == fmi2Error,
              "%s: GetRealStatus", what);
        CHECK(F2(fmi2EnterEventMode)(instance) == fmi2Error, "%s: EnterEventMode", what);
        F2(fmi2FreeInstance)(instance);
    } else {
        fmi3Boolean event, terminate, early;
        fmi3Float64 last;
        F3(fmi3FreeInstance)(instance);
        CHECK(F3(fmi3DoStep)(instance, 0.0, T_STEP, fmi3True, &event, &terminate, &early, &last)
              == fmi3Error, "%s: DoStep", what);
        CHECK(F3(fmi3GetFloat64)(instance, &vr, 1, &value, 1) == fmi3Error, "%s: GetFloat64",
              what);
        CHECK(F3(fmi3SetFloat64)(instance, &vr, 1, &value, 1) == fmi3Error, "%s: SetFloat64",
              what);
        CHECK(F3(fmi3Reset)(instance) == fmi3Error, "%s: Reset", what);
        CHECK(F3(fmi3EnterConfigurationMode)(instance) == fmi3Error, "%s: EnterConfiguration",
              what);
        CHECK(F3(fmi3GetFMUState)(instance, &state) == fmi3Error && !state, "%s: GetFMUState",
              what);
        CHECK(F3(fmi3EnterEventMode)(instance) == fmi3Error, "%s: EnterEventMode", what);
        F3(fmi3FreeInstance)(instance);
    }
}

/* FMI 2: an instance in Step Mode, freed, then freed again and stepped */
static void useAfterFree(Harness *h, const char *dir) {
    fmi2CallbackFunctions callbacks = {logger2, quarantineCalloc, quarantineFree, NULL, NULL};
    const fmi2ValueReference vr[4] = {vr_y, vr_y + 1, vr_y + 2, vr_y_time};
    const double fix[4] = {10.0, 50.0, -30.0, 0.0};
    char uri[4096];
    void *instance;
    size_t kept;
    uint32_t magic = 0;

    snprintf(uri, sizeof(uri), "file://%s/resources", dir);
    instance = F2(fmi2Instantiate)("freed", fmi2CoSimulation, GUID, uri, &callbacks, fmi2False,
                                   fmi2False);
    CHECK(instance != NULL, "instantiate with the quarantine");
    F2(fmi2SetupExperiment)(instance, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    F2(fmi2EnterInitializationMode)(instance);
    CHECK(F2(fmi2ExitInitializationMode)(instance) == fmi2OK, "initialise");
    F2(fmi2SetReal)(instance, vr, 4, fix);
    CHECK(F2(fmi2DoStep)(instance, 0.0, T_STEP, fmi2True) == fmi2OK, "a step before the free");
    F2(fmi2FreeInstance)(instance);
    kept = quarantined;
    memcpy(&magic, instance, sizeof(magic));
    CHECK(kept > 0 && magic == 0x44454144u, "the freed instance is not marked (0x%08X)",
          (unsigned int)magic);
    refusedCalls(h, instance, "freed instance");
    CHECK(quarantined == kept, "a second free gave back %zu more blocks", quarantined - kept);
    releaseQuarantine();
}

void misuse(Harness *proto, const char *dir) {
    Harness copy = *proto;
    Harness *h = &copy;
    unsigned char *foreign = calloc(1, 65536);    /* never an instance: all zero */
    void *state = NULL;
    size_t nonzero = 0;

    quiet = 1;
    refusedCalls(h, foreign, "foreign instance");
    for (size_t i = 0; i < 65536; i++) {
        nonzero += foreign[i] != 0;
    }
    CHECK(nonzero == 0, "the FMU wrote %zu bytes into a foreign instance", nonzero);
    free(foreign);
    CHECK(instantiate(h, dir, "state as instance", 3, NULL, 30, 30), "instantiate");
    CHECK(getState(h, &state) == 0, "get state");
    refusedCalls(h, state, "an FMU state as the instance");
    freeState(h, &state);
    if (h->version == 2) {
        useAfterFree(h, dir);
    }
    freeInstance(h);
    quiet = 0;
}
