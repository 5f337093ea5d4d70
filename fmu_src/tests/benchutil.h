#ifndef BENCHUTIL_H
#define BENCHUTIL_H

/* What the C benchmark drivers (bench.c, channel_bench.c) share: they load an extracted FMI 3
   FMU with dlopen and time its steps with CLOCK_MONOTONIC. Needs _POSIX_C_SOURCE. */

#include <dlfcn.h>
#include <stdio.h>
#include <time.h>

#include "fmi3FunctionTypes.h"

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

#endif /* BENCHUTIL_H */
