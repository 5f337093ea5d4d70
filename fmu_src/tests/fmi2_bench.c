/* fmi2_bench: times a controller FMU's control step from C through its FMI 2 API only: the
   same loop as fmu_bench (FMI 3), so that an FMI 2 FMU - ours at its fixed size, or the
   pythonfmu peer - is timed without a Python master's per-call cost.

   usage: fmi2_bench [--preload LIB] <extracted FMI 2 FMU folder> <modelIdentifier> <guid>
                     <inputs> <outputs> steps repeats [min_seconds]

   inputs: the value references of one UE's fix and its time stamp, in that order (ours: UE 1's
   y[1,1..3], y_time[1]; the peer's: y[1..3], y_time); outputs: those read every step
   (r_hat[1..3] and every V[m,n]); both comma-separated, a run of consecutive references
   written first-last (1000-1002,1050), since 100 x 100 cells would not fit one argument
   otherwise. One step = set the inputs (a new fix every 100 steps of 1 ms on a 20 m circle, as
   fmu_bench), read the outputs, doStep. Each repeat runs at least `steps` steps and, when
   min_seconds is given, about min_seconds (from a first, untimed run of `steps` steps).
   --preload dlopens LIB with RTLD_GLOBAL before the FMU: a pythonfmu FMU leaves the CPython
   API undefined, to be taken from the host process (normally a Python interpreter), so from C
   libpython must be loaded first.

   Prints one JSON object: the median microseconds per step over the repeats, each repeat's
   value, the medians over the steps with a new fix and over those without (each step timed on
   its own, as fmu_bench does), and fmu_bench's checksum (the first output plus the fourth, of
   the last step: r_hat[1] + V[1,1]), equal to it for our FMU and the same steps. */

#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "benchutil.h"
#include "fmi2FunctionTypes.h"
#include "symbol.h"

#define F(NAME) ((NAME##TYPE *)librarySymbol(library, #NAME))

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env;
    if (status != fmi2OK) {     /* a printf-style message: its arguments follow */
        va_list args;
        va_start(args, message);
        fprintf(stderr, "[%s %s %d] ", instance ? instance : "", category ? category : "",
                (int)status);
        vfprintf(stderr, message ? message : "", args);
        fputc('\n', stderr);
        va_end(args);
    }
}

/* "22-24,8" -> {22, 23, 24, 8}; NULL on a malformed list */
static fmi2ValueReference *parseReferences(const char *text, size_t *count) {
    size_t n = 0, capacity = 16;
    fmi2ValueReference *list = malloc(capacity * sizeof(*list));
    const char *p = text;
    while (list && *p) {
        char *end;
        unsigned long first = strtoul(p, &end, 10), last = first, vr;
        if (end == p) {
            break;
        }
        if (*end == '-') {
            p = end + 1;
            last = strtoul(p, &end, 10);
            if (end == p || last < first) {
                break;
            }
        }
        for (vr = first; vr <= last; vr++) {
            if (n == capacity) {
                fmi2ValueReference *grown = realloc(list, 2 * capacity * sizeof(*list));
                if (!grown) {
                    free(list);
                    return NULL;
                }
                list = grown;
                capacity *= 2;
            }
            list[n++] = (fmi2ValueReference)vr;
        }
        if (*end == '\0') {
            *count = n;
            return list;
        }
        if (*end != ',') {
            break;
        }
        p = end + 1;
    }
    free(list);
    return NULL;
}

/* file:// URI of folder/resources, bytes other than unreserved ones and '/' percent-encoded */
static void resourceUri(const char *folder, char *uri, size_t size) {
    static const char hex[] = "0123456789ABCDEF";
    const char *suffix = "/resources/";
    size_t n = (size_t)snprintf(uri, size, "file://");
    const unsigned char *c;
    for (c = (const unsigned char *)folder; *c && n + 4 < size; c++) {
        if ((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9')
            || strchr("/-._~", *c)) {
            uri[n++] = (char)*c;
        } else {
            uri[n++] = '%';
            uri[n++] = hex[*c >> 4];
            uri[n++] = hex[*c & 15];
        }
    }
    snprintf(uri + n, size - n, "%s", suffix);
}

int main(int argc, char *argv[]) {
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    char path[4096], uri[16384];
    void *library;
    fmi2Component instance;
    fmi2SetRealTYPE *set;
    fmi2GetRealTYPE *get;
    fmi2DoStepTYPE *doStep;
    fmi2ValueReference *vrIn, *vrOut;
    size_t nIn, nOut;
    double in[4], *out, runs[64], fixRuns[64], plainRuns[64], t = 0.0, minSeconds = 0.0;
    long steps, perRepeat, repeats, k = 0, r, i;
    int a = 1;

    if (argc > 2 && strcmp(argv[1], "--preload") == 0) {
        if (!dlopen(argv[2], RTLD_NOW | RTLD_GLOBAL)) {
            fprintf(stderr, "cannot preload %s: %s\n", argv[2], dlerror());
            return 2;
        }
        a = 3;
    }
    if ((argc - a != 7 && argc - a != 8) || (steps = atol(argv[a + 5])) < 1
        || (repeats = atol(argv[a + 6])) < 1 || repeats > 64
        || (argc - a == 8 && (minSeconds = atof(argv[a + 7])) < 0.0)) {
        fprintf(stderr, "usage: %s [--preload LIB] <extracted FMI 2 FMU folder> "
                "<modelIdentifier> <guid> <inputs y1,y2,y3,y_time> <outputs> steps "
                "repeats(1-64) [min_seconds]\n", argv[0]);
        return 2;
    }
    if (!(vrIn = parseReferences(argv[a + 3], &nIn)) || nIn != 4) {
        fprintf(stderr, "inputs: four value references (a fix's x, y, z and time) expected\n");
        return 2;
    }
    if (!(vrOut = parseReferences(argv[a + 4], &nOut)) || nOut < 1) {
        fprintf(stderr, "outputs: a list of value references expected\n");
        return 2;
    }
    snprintf(path, sizeof(path), "%s/binaries/linux64/%s.so", argv[a], argv[a + 1]);
    if (!(library = dlopen(path, RTLD_NOW | RTLD_LOCAL))) {
        fprintf(stderr, "cannot load %s: %s\n", path, dlerror());
        return 2;
    }
    resourceUri(argv[a], uri, sizeof(uri));
    instance = F(fmi2Instantiate)("bench", fmi2CoSimulation, argv[a + 2], uri, &callbacks,
                                  fmi2False, fmi2False);
    if (!instance) {    /* again with logging on: pythonfmu reports why only then */
        instance = F(fmi2Instantiate)("bench", fmi2CoSimulation, argv[a + 2], uri, &callbacks,
                                      fmi2False, fmi2True);
    }
    if (!instance || F(fmi2SetupExperiment)(instance, fmi2False, 0.0, 0.0, fmi2False, 0.0)
                         != fmi2OK
        || F(fmi2EnterInitializationMode)(instance) != fmi2OK
        || F(fmi2ExitInitializationMode)(instance) != fmi2OK) {
        fprintf(stderr, "could not set up an instance of %s\n", argv[a + 1]);
        return 1;
    }
    set = F(fmi2SetReal);
    get = F(fmi2GetReal);
    doStep = F(fmi2DoStep);
    out = malloc(nOut * sizeof(double));
    perRepeat = steps;
    for (r = -(minSeconds > 0.0); r < repeats; r++) {    /* r = -1: the untimed sizing run */
        struct timespec start, end, s0, s1;
        double fixTime = 0.0, plainTime = 0.0, wall;
        long fixSteps = 0, n = r < 0 ? steps : perRepeat;
        clock_gettime(CLOCK_MONOTONIC, &start);
        for (i = 0; i < n; i++, k++) {
            double next = (double)(k + 1) * 1e-3, dt;
            long fix;
            clock_gettime(CLOCK_MONOTONIC, &s0);
            fix = benchFix(k, in);
            if (set(instance, vrIn, 4, in) != fmi2OK || get(instance, vrOut, nOut, out) != fmi2OK
                || doStep(instance, t, next - t, fmi2True) != fmi2OK) {
                fprintf(stderr, "step %ld failed\n", k);
                return 1;
            }
            clock_gettime(CLOCK_MONOTONIC, &s1);
            dt = benchSeconds(&s0, &s1);
            if (fix == k) {
                fixTime += dt;
                fixSteps++;
            } else {
                plainTime += dt;
            }
            t = next;
        }
        clock_gettime(CLOCK_MONOTONIC, &end);
        wall = benchSeconds(&start, &end);
        if (r < 0) {
            double want = ceil(minSeconds / (wall / (double)n));
            perRepeat = want > (double)steps ? (want < 1e9 ? (long)want : 1000000000L) : steps;
            continue;
        }
        runs[r] = 1e6 * wall / (double)n;
        fixRuns[r] = fixSteps ? 1e6 * fixTime / (double)fixSteps : 0.0;
        plainRuns[r] = n > fixSteps ? 1e6 * plainTime / (double)(n - fixSteps) : 0.0;
    }
    printf("{\"model\": \"%s\", \"outputs\": %lu, \"steps\": %ld, \"runs_us\": [", argv[a + 1],
           (unsigned long)nOut, perRepeat);
    for (r = 0; r < repeats; r++) {
        printf("%s%.4f", r ? ", " : "", runs[r]);
    }
    qsort(runs, (size_t)repeats, sizeof(double), benchCompare);
    qsort(fixRuns, (size_t)repeats, sizeof(double), benchCompare);
    qsort(plainRuns, (size_t)repeats, sizeof(double), benchCompare);
    printf("], \"us_per_step\": %.4f, \"us_fix_step\": %.4f, \"us_plain_step\": %.4f, "
           "\"checksum\": %.17g}\n", runs[repeats / 2], fixRuns[repeats / 2],
           plainRuns[repeats / 2], out[0] + out[nOut > 3 ? 3 : nOut - 1]);
    fflush(stdout);
    F(fmi2Terminate)(instance);
    F(fmi2FreeInstance)(instance);
    free(out);
    free(vrIn);
    free(vrOut);
    /* no dlclose: a pythonfmu FMU's interpreter is not made to be unloaded and loaded again.
       And no exit() either: pythonfmu 0.7's library frees its interpreter's state in a static
       destructor and then reads it in its own fini function (valgrind: a read after free in
       finalizePythonInterpreter, under exit), which glibc may abort on ("free(): corrupted
       unsorted chunks") after the results are out. _exit skips the libraries' exit code. */
    _exit(0);
}
