/* channel_bench: times the RISChannel FMU's step from C, through its FMI 3 API only.

   usage: channel_bench <extracted FMI 3 RISChannel folder> M N steps repeats reflection

   One step = set V (M x N voltages of a slowly turning beam), r_hat and p (a UE on a 20 m
   circle), read P_r, P_ideal and loss, doStep by 1 ms; reflection 1 (ideal) or 2 (varactor),
   t_d = 20 ms. Prints one JSON object: the median microseconds per step over the repeats. */

#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "config.h"
#include "benchutil.h"
#include "fmi3FunctionTypes.h"
#include "symbol.h"

#define F(NAME) ((NAME##TYPE *)librarySymbol(library, #NAME))

int main(int argc, char *argv[]) {
    char uri[4096];
    void *library;
    fmi3Instance instance;
    fmi3UInt64 size[2];
    fmi3Int64 reflection;
    fmi3ValueReference vrSize[2] = {vr_M, vr_N}, vrReflection = vr_reflection, vrTd = vr_t_d;
    fmi3ValueReference vrIn[3] = {vr_V, vr_r_hat, vr_p}, vrOut[3] = {vr_P_r, vr_P_ideal, vr_loss};
    double *in, out[3], runs[64], t = 0.0, td = 0.02;
    long steps, repeats, k = 0, r, i;
    size_t cells, c;

    if (argc != 7 || (steps = atol(argv[4])) < 1 || (repeats = atol(argv[5])) < 1
        || repeats > 64 || ((reflection = atol(argv[6])) != 1 && reflection != 2)) {
        fprintf(stderr, "usage: %s <extracted FMI 3 RISChannel folder> M N steps "
                "repeats(1-64) reflection(1 ideal, 2 varactor)\n", argv[0]);
        return 2;
    }
    size[0] = strtoull(argv[2], NULL, 10);
    size[1] = strtoull(argv[3], NULL, 10);
    cells = (size_t)(size[0] * size[1]);
    if (!(library = benchLoad(argv[1], "RISChannel", uri))) {
        return 2;
    }
    if (!(instance = benchInstance(library, uri, "bench", vrSize, size, vrReflection, reflection,
                                   &vrTd, &td))) {
        fprintf(stderr, "could not set up a %s x %s instance\n", argv[2], argv[3]);
        return 1;
    }
    in = malloc((cells + 6) * sizeof(double));
    for (r = 0; r < repeats; r++) {
        struct timespec start, end;
        clock_gettime(CLOCK_MONOTONIC, &start);
        for (i = 0; i < steps; i++, k++) {
            fmi3Boolean event, terminate, early;
            double next = (double)(k + 1) * 1e-3, angle = 0.5 * (double)k * 1e-3;
            for (c = 0; c < cells; c++) {        /* a setting that changes every step */
                in[c] = 6.0 + 5.0 * sin(angle + 0.01 * (double)c);
            }
            in[cells] = in[cells + 3] = 10.0 + 20.0 * cos(angle);
            in[cells + 1] = in[cells + 4] = 50.0 + 20.0 * sin(angle);
            in[cells + 2] = in[cells + 5] = -30.0;
            if (F(fmi3SetFloat64)(instance, vrIn, 3, in, cells + 6) > fmi3Warning
                || F(fmi3GetFloat64)(instance, vrOut, 3, out, 3) > fmi3Warning
                || F(fmi3DoStep)(instance, t, next - t, fmi3True, &event, &terminate, &early,
                                 &t) > fmi3Warning) {
                fprintf(stderr, "step %ld failed\n", k);
                return 1;
            }
            t = next;
        }
        clock_gettime(CLOCK_MONOTONIC, &end);
        runs[r] = 1e6 * benchSeconds(&start, &end) / (double)steps;
    }
    qsort(runs, (size_t)repeats, sizeof(double), benchCompare);
    printf("{\"M\": %s, \"N\": %s, \"reflection\": %lld, \"steps\": %ld, \"us_per_step\": %.4f, "
           "\"P_r\": %.17g}\n", argv[2], argv[3], (long long)reflection, steps, runs[repeats / 2],
           out[0]);
    F(fmi3FreeInstance)(instance);
    free(in);
    dlclose(library);
    return 0;
}
