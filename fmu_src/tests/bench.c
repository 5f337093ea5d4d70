/* fmu_bench: times the controller FMU's control step from C, through its FMI 3 API only.

   usage: fmu_bench <extracted FMI 3 FMU folder> M N steps repeats [mode]

   One step = set y and y_time (a new fix every 100 steps of 1 ms on a 20 m circle), read r_hat
   and the M x N voltages, doStep; mode is the FMU's mode number (default 3, OPA). Prints one
   JSON object: the median microseconds per step over the repeats, each repeat's value, the
   medians over the steps that bring a new fix (each timed on its own) and over those that do
   not (the rest of the repeat's time: two clock readings in every step would add ~40 ns to
   it), the heap memory one configured instance holds (glibc's mallinfo2 over MEMORY_INSTANCES
   instances; -1 where unavailable), "v_hash", a 64-bit FNV-1a hash of the bytes of the last V
   read (plain_step prints the hash of its last V for the same M N steps repeats), and
   "fallback_cells": the cells of the timed steps whose phase took the FMU's exact scalar
   fallback (the C library's fmod), from its diagnostic function risControllerFallbackCells
   (null where the binary has none), with "fallback_cells_per_step" and "cells". */

#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "config.h"
#include "benchutil.h"
#include "fmi3FunctionTypes.h"
#include "symbol.h"

#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
#include <malloc.h>
static double heapBytes(void) {
    struct mallinfo2 m = mallinfo2();
    return (double)m.uordblks + (double)m.hblkhd;   /* in use: arena + mmapped blocks */
}
#else
static double heapBytes(void) {
    return -1.0;
}
#endif

#define MEMORY_INSTANCES 16

typedef unsigned long long FallbackCellsFunction(const void *instance);

/* the FMU's diagnostic count (model.c), NULL where the binary does not have it */
static FallbackCellsFunction *fallbackCounter(void *library) {
    void *address = dlsym(library, "risControllerFallbackCells");
    FallbackCellsFunction *f = NULL;
    if (address) {
        memcpy(&f, &address, sizeof(f));
    }
    return f;
}

static unsigned long long fnv1a(const double *v, size_t n) {
    const unsigned char *p = (const unsigned char *)v;
    unsigned long long h = 14695981039346656037ULL;
    for (size_t i = 0; i < n * sizeof(double); i++) {
        h = (h ^ p[i]) * 1099511628211ULL;
    }
    return h;
}

#define F(NAME) ((NAME##TYPE *)librarySymbol(library, #NAME))

/* an instance of the given size in Step Mode, its outputs read once if out is given; NULL
   (nothing left allocated) on failure */
static fmi3Instance setUp(void *library, const char *uri, const fmi3UInt64 size[2],
                          const char *name, double *out, size_t cells, fmi3Int64 mode) {
    fmi3ValueReference vrSize[2] = {vr_M, vr_N}, vrOut[2] = {vr_r_hat, vr_V};
    fmi3Instance instance = benchInstance(library, uri, name, vrSize, size, vr_mode, mode, NULL,
                                          NULL);
    if (instance && out && F(fmi3GetFloat64)(instance, vrOut, 2, out, cells + 3) != fmi3OK) {
        F(fmi3FreeInstance)(instance);
        return NULL;
    }
    return instance;
}

/* heap bytes per configured instance (-1 where glibc's mallinfo2 is missing) */
static double instanceMemory(void *library, const char *uri, const fmi3UInt64 size[2],
                             double *out, size_t cells) {
    fmi3Instance instances[MEMORY_INSTANCES];
    double before = heapBytes(), after;
    int i, n = 0;
    for (i = 0; i < MEMORY_INSTANCES; i++) {
        if (!(instances[n] = setUp(library, uri, size, "memory", out, cells, 3))) {
            break;
        }
        n++;
    }
    after = heapBytes();
    for (i = 0; i < n; i++) {
        F(fmi3FreeInstance)(instances[i]);
    }
    return before < 0.0 || n < MEMORY_INSTANCES ? -1.0 : (after - before) / MEMORY_INSTANCES;
}

int main(int argc, char *argv[]) {
    char uri[4096];
    void *library;
    fmi3Instance instance;
    fmi3UInt64 size[2];
    fmi3ValueReference vrIn[2] = {vr_y, vr_y_time}, vrOut[2] = {vr_r_hat, vr_V};
    fmi3SetFloat64TYPE *set;
    fmi3GetFloat64TYPE *get;
    fmi3DoStepTYPE *doStep;
    double in[4], *out, runs[64], fixRuns[64], plainRuns[64], t = 0.0, checksum;
    FallbackCellsFunction *fallback;
    unsigned long long fallbackBefore = 0, fallbackCells = 0, hash;
    long steps, repeats, k = 0, r, i;
    fmi3Int64 mode = 3;
    size_t cells;

    if ((argc != 6 && argc != 7) || (steps = atol(argv[4])) < 1 || (repeats = atol(argv[5])) < 1
        || repeats > 64 || (argc == 7 && (mode = atol(argv[6])) < 1)) {
        fprintf(stderr, "usage: %s <extracted FMI 3 FMU folder> M N steps repeats(1-64) "
                "[mode]\n", argv[0]);
        return 2;
    }
    size[0] = strtoull(argv[2], NULL, 10);
    size[1] = strtoull(argv[3], NULL, 10);
    cells = (size_t)(size[0] * size[1]);
    if (!(library = benchLoad(argv[1], "RISController", uri))) {
        return 2;
    }
    if (!(instance = setUp(library, uri, size, "bench", NULL, 0, mode))) {
        fprintf(stderr, "could not set up a %s x %s instance\n", argv[2], argv[3]);
        return 1;
    }
    set = F(fmi3SetFloat64);
    get = F(fmi3GetFloat64);
    doStep = F(fmi3DoStep);
    out = malloc((cells + 3) * sizeof(double));
    if ((fallback = fallbackCounter(library))) {
        fallbackBefore = fallback(instance);
    }
    for (r = 0; r < repeats; r++) {
        struct timespec start, end, s0, s1;
        double fixTime = 0.0, total;
        long fixSteps = 0;
        clock_gettime(CLOCK_MONOTONIC, &start);
        for (i = 0; i < steps; i++, k++) {
            fmi3Boolean event, terminate, early;
            double next = (double)(k + 1) * 1e-3;
            long fix = benchFix(k, in);
            if (fix == k) {
                clock_gettime(CLOCK_MONOTONIC, &s0);
            }
            if (set(instance, vrIn, 2, in, 4) != fmi3OK || get(instance, vrOut, 2, out, cells + 3)
                != fmi3OK || doStep(instance, t, next - t, fmi3True, &event, &terminate, &early,
                                    &t) != fmi3OK) {
                fprintf(stderr, "step %ld failed\n", k);
                return 1;
            }
            if (fix == k) {
                clock_gettime(CLOCK_MONOTONIC, &s1);
                fixTime += benchSeconds(&s0, &s1);
                fixSteps++;
            }
            t = next;
        }
        clock_gettime(CLOCK_MONOTONIC, &end);
        total = benchSeconds(&start, &end);
        runs[r] = 1e6 * total / (double)steps;
        fixRuns[r] = fixSteps ? 1e6 * fixTime / (double)fixSteps : 0.0;
        plainRuns[r] = steps > fixSteps ? 1e6 * (total - fixTime) / (double)(steps - fixSteps)
                                        : 0.0;
    }
    printf("{\"M\": %s, \"N\": %s, \"mode\": %lld, \"steps\": %ld, \"runs_us\": [", argv[2],
           argv[3], (long long)mode, steps);
    for (r = 0; r < repeats; r++) {
        printf("%s%.4f", r ? ", " : "", runs[r]);
    }
    qsort(runs, (size_t)repeats, sizeof(double), benchCompare);
    qsort(fixRuns, (size_t)repeats, sizeof(double), benchCompare);
    qsort(plainRuns, (size_t)repeats, sizeof(double), benchCompare);
    checksum = out[0] + out[3];
    hash = fnv1a(out + 3, cells);
    if (fallback) {
        fallbackCells = fallback(instance) - fallbackBefore;
        printf("], \"fallback_cells\": %llu, \"fallback_cells_per_step\": %.6g", fallbackCells,
               (double)fallbackCells / (double)(steps * repeats));
    } else {
        printf("], \"fallback_cells\": null, \"fallback_cells_per_step\": null");
    }
    printf(", \"cells\": %zu, \"v_hash\": \"%016llx\"", cells, hash);
    printf(", \"us_per_step\": %.4f, \"us_fix_step\": %.4f, \"us_plain_step\": %.4f, "
           "\"checksum\": %.17g, \"heap_bytes_per_instance\": %.0f}\n", runs[repeats / 2],
           fixRuns[repeats / 2], plainRuns[repeats / 2], checksum,
           instanceMemory(library, uri, size, out, cells));
    F(fmi3FreeInstance)(instance);
    free(out);
    dlclose(library);
    return 0;
}
