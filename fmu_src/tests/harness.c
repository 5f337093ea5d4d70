/* fmpy-free test harness: loads a controller FMU's shared library with dlopen and drives it
   through its FMI API only. Used for valgrind / sanitizer runs and as a benchmark driver.

   usage: fmu_harness 2|3 <extracted FMU folder> [steps] [mode] [fuzz calls]

   It runs a UE1-like track (fix every 100 steps of 1 ms), saves and serializes the FMU state
   half-way, replays the second half from both and checks the outputs are identical, exercises
   error paths, bad inputs, misuse of the instance handle (badinputs.c) and random call
   sequences (fuzz calls, default 20000), replays the shared test vectors the FMU ships in
   extra/ (vectors.c) and prints a checksum and the time per step. Exit status 0: all checks
   passed. */

#include "harness.h"

#include <limits.h>
#include <unistd.h>

int failures = 0;
int quiet = 0;

void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                    fmi2String category, fmi2String message, ...) {
    va_list args;
    (void)env;
    if (quiet || status == fmi2OK) {
        return;
    }
    va_start(args, message);
    fprintf(stderr, "[%s %s %d] ", name, category, (int)status);
    vfprintf(stderr, message, args);
    fprintf(stderr, "\n");
    va_end(args);
}

void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                    fmi3String message) {
    (void)env;
    if (!quiet && status != fmi3OK) {
        fprintf(stderr, "[%s %d] %s\n", category, (int)status, message);
    }
}

Function *symbol(const Harness *h, const char *name) {
    return librarySymbol(h->library, name);
}

static void *countingCalloc(size_t nobj, size_t size) {
    void *p = calloc(nobj, size);
    allocations += p != NULL;
    return p;
}

static void countingFree(void *p) {
    allocations -= p != NULL;
    free(p);
}

long allocations = 0;
static fmi2CallbackFunctions callbacks2 = {logger2, countingCalloc, countingFree, NULL, NULL};

int instantiate(Harness *h, const char *dir, const char *name, int mode,
                       const char *lutFile, size_t M, size_t N) {
    return instantiateWith(h, dir, name, mode, lutFile, M, N, NULL, 0);
}

int instantiateWith(Harness *h, const char *dir, const char *name, int mode, const char *lutFile,
                    size_t M, size_t N, const RealParameter reals[], size_t nReals) {
    char uri[4096];
    int ok;
    h->cells = M * N;
    if (h->version == 2) {
        fmi2Integer modeValue = mode;
        fmi2ValueReference vrMode = vr_mode, vrLut = vr_lut_file;
        snprintf(uri, sizeof(uri), "file://%s/resources", dir);
        h->instance = F2(fmi2Instantiate)(name, fmi2CoSimulation, GUID, uri, &callbacks2,
                                          fmi2False, fmi2False);
        if (!h->instance) {
            return 0;
        }
        F2(fmi2SetupExperiment)(h->instance, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        F2(fmi2EnterInitializationMode)(h->instance);
        F2(fmi2SetInteger)(h->instance, &vrMode, 1, &modeValue);
        if (h->K > 0) {
            fmi2ValueReference vrK = vr_K, vrSwitch = vr_switch_ahead;
            fmi2Integer K = (fmi2Integer)h->K;
            fmi2Boolean ahead = h->switchAhead ? fmi2True : fmi2False;
            F2(fmi2SetInteger)(h->instance, &vrK, 1, &K);
            F2(fmi2SetBoolean)(h->instance, &vrSwitch, 1, &ahead);
        }
        if (lutFile) {
            F2(fmi2SetString)(h->instance, &vrLut, 1, &lutFile);
        }
        for (size_t i = 0; i < nReals; i++) {
            F2(fmi2SetReal)(h->instance, &reals[i].vr, 1, &reals[i].value);
        }
        ok = F2(fmi2ExitInitializationMode)(h->instance) == fmi2OK;
    } else {
        fmi3Int64 modeValue = mode;
        fmi3UInt64 size[3] = {M, N, h->K};
        fmi3ValueReference vrMode = vr_mode, vrLut = vr_lut_file, vrSize[3] = {vr_M, vr_N, vr_K};
        fmi3ValueReference vrSwitch = vr_switch_ahead;
        fmi3Boolean ahead = h->switchAhead ? fmi3True : fmi3False;
        snprintf(uri, sizeof(uri), "%s/resources/", dir);
        h->instance = F3(fmi3InstantiateCoSimulation)(name, GUID, uri, fmi3False, fmi3False,
                                                      fmi3False, fmi3False, NULL, 0, NULL,
                                                      logger3, NULL);
        if (!h->instance) {
            return 0;
        }
        F3(fmi3EnterConfigurationMode)(h->instance);
        F3(fmi3SetUInt64)(h->instance, vrSize, h->K > 0 ? 3 : 2, size, h->K > 0 ? 3 : 2);
        F3(fmi3ExitConfigurationMode)(h->instance);
        F3(fmi3EnterInitializationMode)(h->instance, fmi3False, 0.0, 0.0, fmi3False, 0.0);
        F3(fmi3SetInt64)(h->instance, &vrMode, 1, &modeValue, 1);
        if (h->K > 0) {
            F3(fmi3SetBoolean)(h->instance, &vrSwitch, 1, &ahead, 1);
        }
        if (lutFile) {
            F3(fmi3SetString)(h->instance, &vrLut, 1, &lutFile, 1);
        }
        for (size_t i = 0; i < nReals; i++) {
            F3(fmi3SetFloat64)(h->instance, &reals[i].vr, 1, &reals[i].value, 1);
        }
        ok = F3(fmi3ExitInitializationMode)(h->instance) == fmi3OK;
    }
    h->set = symbol(h, h->version == 2 ? "fmi2SetReal" : "fmi3SetFloat64");
    h->get = symbol(h, h->version == 2 ? "fmi2GetReal" : "fmi3GetFloat64");
    h->doStep = symbol(h, h->version == 2 ? "fmi2DoStep" : "fmi3DoStep");
    h->nOutVr = 0;
    for (unsigned int i = 0; i < 3; i++) {
        h->outVr[h->nOutVr++] = vr_r_hat + (h->version == 2 ? i : 0);
        if (h->version == 3) {
            break;
        }
    }
    h->outVr[h->nOutVr++] = vr_T_A;
    for (unsigned int i = 0; i < (h->version == 2 ? h->cells : 1); i++) {
        h->outVr[h->nOutVr++] = vr_V + i;
    }
    return ok;
}

void freeInstance(Harness *h) {
    if (h->version == 2) {
        F2(fmi2FreeInstance)(h->instance);
    } else {
        F3(fmi3FreeInstance)(h->instance);
    }
    h->instance = NULL;
}

void truePosition(double t, double p[3]) {
    p[0] = 10.0 + 20.0 * t;
    p[1] = 50.0 - 2.0 * t * t;
    p[2] = -30.0;
}

/* one control step k: newest fix -> outputs (r_hat, T_A, V) -> doStep; returns the status */
int step(Harness *h, long k, double out[]) {
    double t = (double)k * T_STEP;
    long q = k / 100;
    double fix[4];
    int status;
    truePosition((double)q * 0.1, fix);
    fix[3] = (double)q * 0.1;
    if (h->version == 2) {
        fmi2ValueReference vrIn[4] = {vr_y, vr_y + 1, vr_y + 2, vr_y_time};
        status = ((fmi2SetRealTYPE *)h->set)(h->instance, vrIn, 4, fix);
        status |= ((fmi2GetRealTYPE *)h->get)(h->instance, h->outVr, h->nOutVr, out);
        status |= ((fmi2DoStepTYPE *)h->doStep)(h->instance, t, T_STEP, fmi2True);
    } else {
        fmi3ValueReference vrIn[2] = {vr_y, vr_y_time};
        fmi3Boolean event, terminate, early;
        fmi3Float64 last;
        status = ((fmi3SetFloat64TYPE *)h->set)(h->instance, vrIn, 2, fix, 4);
        status |= ((fmi3GetFloat64TYPE *)h->get)(h->instance, h->outVr, h->nOutVr, out,
                                                 4 + h->cells);
        status |= ((fmi3DoStepTYPE *)h->doStep)(h->instance, t, T_STEP, fmi3True, &event,
                                                &terminate, &early, &last);
    }
    return status;
}

static double checksum(const double out[], size_t n) {
    double sum = 0.0;
    for (size_t i = 0; i < n; i++) {
        sum += out[i] * (double)(i % 7 + 1);
    }
    return sum;
}

static double run(Harness *h, long from, long to, double *trace) {
    double out[4 + HARNESS_CELLS];
    double sum = 0.0;
    for (long k = from; k < to; k++) {
        CHECK(step(h, k, out) == 0, "step %ld failed", k);
        if (trace) {
            trace[k - from] = checksum(out, 4 + h->cells);
        }
        sum += checksum(out, 4 + h->cells);
    }
    return sum;
}

static void stateRoundTrip(Harness *h, long steps) {
    long half = steps / 2;
    void *state = NULL, *restored = NULL;
    size_t size = 0;
    char *bytes;
    double *a = calloc((size_t)(steps - half), sizeof(double));
    double *b = calloc((size_t)(steps - half), sizeof(double));
    double *c = calloc((size_t)(steps - half), sizeof(double));

    run(h, 0, half, NULL);
    if (h->version == 2) {
        CHECK(F2(fmi2GetFMUstate)(h->instance, &state) == fmi2OK, "get state");
        CHECK(F2(fmi2SerializedFMUstateSize)(h->instance, state, &size) == fmi2OK, "size");
        bytes = malloc(size);
        CHECK(F2(fmi2SerializeFMUstate)(h->instance, state, bytes, size) == fmi2OK, "serialize");
        run(h, half, steps, a);
        CHECK(F2(fmi2SetFMUstate)(h->instance, state) == fmi2OK, "set state");
        run(h, half, steps, b);
        CHECK(F2(fmi2DeSerializeFMUstate)(h->instance, bytes, size, &restored) == fmi2OK, "de");
        CHECK(F2(fmi2SetFMUstate)(h->instance, restored) == fmi2OK, "set restored");
        run(h, half, steps, c);
        F2(fmi2FreeFMUstate)(h->instance, &state);
        F2(fmi2FreeFMUstate)(h->instance, &restored);
    } else {
        CHECK(F3(fmi3GetFMUState)(h->instance, &state) == fmi3OK, "get state");
        CHECK(F3(fmi3SerializedFMUStateSize)(h->instance, state, &size) == fmi3OK, "size");
        bytes = malloc(size);
        CHECK(F3(fmi3SerializeFMUState)(h->instance, state, (fmi3Byte *)bytes, size) == fmi3OK,
              "serialize");
        run(h, half, steps, a);
        CHECK(F3(fmi3SetFMUState)(h->instance, state) == fmi3OK, "set state");
        run(h, half, steps, b);
        CHECK(F3(fmi3DeserializeFMUState)(h->instance, (fmi3Byte *)bytes, size, &restored)
              == fmi3OK, "deserialize");
        CHECK(F3(fmi3SetFMUState)(h->instance, restored) == fmi3OK, "set restored");
        run(h, half, steps, c);
        F3(fmi3FreeFMUState)(h->instance, &state);
        F3(fmi3FreeFMUState)(h->instance, &restored);
    }
    CHECK(memcmp(a, b, (size_t)(steps - half) * sizeof(double)) == 0, "replay differs");
    CHECK(memcmp(a, c, (size_t)(steps - half) * sizeof(double)) == 0, "deserialized differs");
    free(bytes);
    free(a);
    free(b);
    free(c);
}

static void errorPaths(Harness *h, const char *dir) {
    Harness bad = *h;
    quiet = 1;
    if (h->version == 2) {
        F2(fmi2FreeInstance)(NULL);
        CHECK(F2(fmi2Instantiate)("x", fmi2CoSimulation, "{wrong}", "", &callbacks2, 0, 0)
              == NULL, "wrong GUID accepted");
        CHECK(F2(fmi2DoStep)(h->instance, -1.0, T_STEP, fmi2True) == fmi2Error, "bad time");
    } else {
        F3(fmi3FreeInstance)(NULL);
        CHECK(F3(fmi3InstantiateCoSimulation)("x", "{wrong}", "", 0, 0, 0, 0, NULL, 0, NULL,
                                              logger3, NULL) == NULL, "wrong token accepted");
    }
    CHECK(!instantiate(&bad, dir, "bad", 3, "/nonexistent/lut.csv", 30, 30),
          "a missing LUT file was accepted");
    freeInstance(&bad);
    quiet = 0;
}

/* FMI 2 allows three spellings of a local resource URI; each must find the shipped LUT. */
static void resourceUriForms(const Harness *h, const char *dir) {
    static const char *forms[] = {"file://localhost%s/resources", "file:%s/resources",
                                  "file://%s/resources/"};
    char cwd[PATH_MAX], absolute[2 * PATH_MAX + 2], uri[2 * PATH_MAX + 64];
    if (strlen(dir) >= PATH_MAX) {
        CHECK(0, "path too long: %s", dir);
        return;
    }
    if (dir[0] == '/') {
        snprintf(absolute, sizeof(absolute), "%s", dir);
    } else if (getcwd(cwd, sizeof(cwd))) {
        snprintf(absolute, sizeof(absolute), "%s/%s", cwd, dir);
    } else {
        CHECK(0, "cannot resolve %s", dir);
        return;
    }
    for (size_t i = 0; i < sizeof(forms) / sizeof(forms[0]); i++) {
        fmi2Component c;
        snprintf(uri, sizeof(uri), forms[i], absolute);
        c = F2(fmi2Instantiate)("uri", fmi2CoSimulation, GUID, uri, &callbacks2, fmi2False,
                                fmi2False);
        CHECK(c != NULL, "resource URI %s refused", uri);
        if (!c) {
            continue;
        }
        F2(fmi2SetupExperiment)(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        F2(fmi2EnterInitializationMode)(c);
        CHECK(F2(fmi2ExitInitializationMode)(c) == fmi2OK, "no LUT found through %s", uri);
        CHECK(F2(fmi2DoStep)(c, 0.0, T_STEP, fmi2True) == fmi2OK, "step after %s", uri);
        F2(fmi2FreeInstance)(c);
    }
}

int main(int argc, char *argv[]) {
    Harness harness;
    Harness *h = &harness;
    char path[4096];
    long steps = argc > 3 ? atol(argv[3]) : 3000;
    int mode = argc > 4 ? atoi(argv[4]) : 3;
    long calls = argc > 5 ? atol(argv[5]) : 20000;
    struct timespec start, end;
    double seconds, sum;

    if (argc < 3 || (argv[1][0] != '2' && argv[1][0] != '3') || steps < 2) {
        fprintf(stderr, "usage: %s 2|3 <extracted FMU folder> [steps] [mode] [fuzz calls]\n",
                argv[0]);
        return 2;
    }
    memset(h, 0, sizeof(*h));
    h->version = argv[1][0] - '0';
    snprintf(path, sizeof(path), "%s/binaries/%s/RISController.so", argv[2],
             h->version == 2 ? "linux64" : "x86_64-linux");
    h->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h->library) {
        fprintf(stderr, "cannot load %s: %s\n", path, dlerror());
        return 2;
    }
    CHECK(instantiate(h, argv[2], "bench", mode, NULL, 30, 30), "instantiate failed");
    clock_gettime(CLOCK_MONOTONIC, &start);
    sum = run(h, 0, steps, NULL);
    clock_gettime(CLOCK_MONOTONIC, &end);
    seconds = (double)(end.tv_sec - start.tv_sec) + 1e-9 * (double)(end.tv_nsec - start.tv_nsec);
    printf("FMI %d, mode %d: %ld steps, %.3f us/step (set y, get r_hat, T_A and %zu V, doStep), "
           "checksum %.17g\n", h->version, mode, steps, 1e6 * seconds / (double)steps, h->cells,
           sum);
    if (h->version == 2) {
        F2(fmi2Reset)(h->instance);
        F2(fmi2SetupExperiment)(h->instance, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        F2(fmi2EnterInitializationMode)(h->instance);
        F2(fmi2ExitInitializationMode)(h->instance);
    } else {
        F3(fmi3Reset)(h->instance);
        F3(fmi3EnterInitializationMode)(h->instance, fmi3False, 0.0, 0.0, fmi3False, 0.0);
        F3(fmi3ExitInitializationMode)(h->instance);
    }
    stateRoundTrip(h, steps < 400 ? steps : 400);
    errorPaths(h, argv[2]);
    if (h->version == 2) {
        resourceUriForms(h, argv[2]);
    }
    freeInstance(h);
    if (h->version == 3) {
        Harness small = *h;
        CHECK(instantiate(&small, argv[2], "small", mode, NULL, 4, 6), "4 x 6 instance");
        run(&small, 0, 300, NULL);
        freeInstance(&small);
    }
    badInputs(h, argv[2]);
    misuse(h, argv[2]);
    randomCalls(h, argv[2], calls, 1);
    checkVectors(h, argv[2]);
    if (h->version == 2) {
        CHECK(allocations == 0, "%ld blocks allocated through the callbacks were not freed",
              allocations);
    }
    printf("bad inputs and %ld random calls checked\n", calls);
    dlclose(h->library);
    printf("%s\n", failures ? "FAILED" : "all checks passed");
    return failures ? 1 : 0;
}
