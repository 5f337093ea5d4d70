#ifndef BENCHUTIL_H
#define BENCHUTIL_H

/* What the C benchmark drivers (bench.c, fmi2_bench.c, plain_step.c, channel_bench.c) share:
   they load an extracted FMU with dlopen, drive it with the same fix sequence and time its
   steps with CLOCK_MONOTONIC. Needs _POSIX_C_SOURCE. */

#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <time.h>

#include "fmi3FunctionTypes.h"
#include "symbol.h"

#define BENCH_FIX_EVERY 100     /* steps of 1 ms between fixes */

/* the fix of step k, (y[3], y_time) into in[4]: a new one every BENCH_FIX_EVERY steps, on a
   20 m circle at 10 m/s (bounded however long the run); returns the step of that fix */
static inline long benchFix(long k, double in[4]) {
    long fix = k / BENCH_FIX_EVERY * BENCH_FIX_EVERY;
    in[3] = (double)fix * 1e-3;
    in[0] = 10.0 + 20.0 * cos(0.5 * in[3]);
    in[1] = 50.0 + 20.0 * sin(0.5 * in[3]);
    in[2] = -30.0;
    return fix;
}

/* the FMU's messages other than OK on stderr */
static inline void benchLogger(fmi3InstanceEnvironment env, fmi3Status status,
                               fmi3String category, fmi3String message) {
    (void)env;
    if (status != fmi3OK) {
        fprintf(stderr, "[%s %d] %s\n", category, (int)status, message);
    }
}

/* ascending doubles, for qsort */
static inline int benchCompare(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static inline double benchSeconds(const struct timespec *start, const struct timespec *end) {
    return (double)(end->tv_sec - start->tv_sec) + 1e-9 * (double)(end->tv_nsec - start->tv_nsec);
}

/* the library of the FMU extracted to folder (its resource URI into uri), NULL (reported) if
   it cannot be loaded */
static inline void *benchLoad(const char *folder, const char *model, char uri[4096]) {
    char path[4096];
    void *library;
    snprintf(path, sizeof(path), "%s/binaries/x86_64-linux/%s.so", folder, model);
    snprintf(uri, 4096, "%s/resources/", folder);
    if (!(library = dlopen(path, RTLD_NOW | RTLD_LOCAL))) {
        fprintf(stderr, "cannot load %s: %s\n", path, dlerror());
    }
    return library;
}

#ifdef INSTANTIATION_TOKEN     /* the FMI 3 drivers (a model's config.h) */
#define BENCH_F(NAME) ((NAME##TYPE *)librarySymbol(library, #NAME))

/* an FMI 3 instance of the model in library in Step Mode: sized (vrSize, size) in Configuration
   Mode, then in Initialization Mode the Int64 choice (vrChoice: the controller's mode, the
   channel's reflection) and, where vrReal is given, one Float64; NULL (freed) on failure */
static inline fmi3Instance benchInstance(void *library, const char *uri, const char *name,
                                         const fmi3ValueReference vrSize[2],
                                         const fmi3UInt64 size[2], fmi3ValueReference vrChoice,
                                         fmi3Int64 choice, const fmi3ValueReference *vrReal,
                                         const double *real) {
    fmi3Instance instance = BENCH_F(fmi3InstantiateCoSimulation)(
        name, INSTANTIATION_TOKEN, uri, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0, NULL,
        benchLogger, NULL);
    if (!instance) {
        return NULL;
    }
    if (BENCH_F(fmi3EnterConfigurationMode)(instance) != fmi3OK
        || BENCH_F(fmi3SetUInt64)(instance, vrSize, 2, size, 2) != fmi3OK
        || BENCH_F(fmi3ExitConfigurationMode)(instance) != fmi3OK
        || BENCH_F(fmi3EnterInitializationMode)(instance, fmi3False, 0.0, 0.0, fmi3False, 0.0)
           != fmi3OK
        || BENCH_F(fmi3SetInt64)(instance, &vrChoice, 1, &choice, 1) != fmi3OK
        || (vrReal && BENCH_F(fmi3SetFloat64)(instance, vrReal, 1, real, 1) != fmi3OK)
        || BENCH_F(fmi3ExitInitializationMode)(instance) != fmi3OK) {
        BENCH_F(fmi3FreeInstance)(instance);
        return NULL;
    }
    return instance;
}
#endif

#endif /* BENCHUTIL_H */
