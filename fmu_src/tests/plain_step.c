/* plain_step: the baseline of `ris-cosim bench` - the controller FMU's step (OPA) written as a
   straightforward C loop, built -O3 -march=native, to time the FMU against.

   usage: plain_step <extracted FMI 3 FMU folder | LUT file> M N steps repeats

   The same fix sequence as fmu_bench (a fix every 100 steps of 1 ms on the 20 m circle), the
   OPA observer and prediction inline, then per cell the reference's phase with the C library's
   sqrt and fmod, the LUT bin with floor and a clamp, and the voltage read from the table. Only
   the set-up (the LUT file's parser, the cell centres and the BS distances) is the FMU's code.
   Built in ISO C mode (-std=c99), where GCC contracts no a * b + c into an FMA, so the loop's
   numbers are the reference's.

   Given an FMU folder (its resources/lut.csv is the table), it first runs the FMU's binary
   beside the loop for up to CHECK_STEPS steps (untimed) and compares V bit for bit. Prints one
   JSON object: "us_per_step" (the median over the repeats), "runs_us" (each repeat),
   "v_checked_steps" and "v_mismatched_steps" (0 / null without an FMU), "v_identical" (true,
   false or null), and "v_hash", a 64-bit FNV-1a hash of the last timed step's V bytes (fmu_bench
   prints the same hash for the same M N steps repeats). */

#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "config.h"
#include "constants.h"
#include "benchutil.h"
#include "fmi3FunctionTypes.h"
#include "symbol.h"

#define CHECK_STEPS 1000
#define FIX_EVERY BENCH_FIX_EVERY

#define F(NAME) ((NAME##TYPE *)librarySymbol(library, #NAME))

typedef struct {
    size_t cells, L;
    double k0, scale, *cells3, *distTx, *lut;
} Tables;

/* the OPA observer's last three fixes, newest first, and its estimates */
typedef struct {
    double y[3][3], t[3], v[3], a[3];
    long count;
} Track;

static int regular(double h) {
    return fabs(h - DEFAULT_T_M) <= REGULAR_TOLERANCE * DEFAULT_T_M;
}

static void observe(Track *tr, const double y[3], double t) {
    memmove(tr->y[1], tr->y[0], 2 * sizeof(tr->y[0]));
    memmove(tr->t + 1, tr->t, 2 * sizeof(tr->t[0]));
    memcpy(tr->y[0], y, sizeof(tr->y[0]));
    tr->t[0] = t;
    tr->count++;
    for (int i = 0; i < 3; i++) {
        double h1 = tr->t[0] - tr->t[1], h2 = tr->t[1] - tr->t[2];
        if (tr->count == 1) {
            tr->v[i] = tr->a[i] = 0.0;
        } else if (tr->count == 2) {
            tr->v[i] = regular(h1) ? (tr->y[0][i] - tr->y[1][i]) / DEFAULT_T_M
                                   : (tr->y[0][i] - tr->y[1][i]) / h1;
            tr->a[i] = 0.0;
        } else if (regular(h1) && regular(h2)) {
            tr->v[i] = (3.0 * tr->y[0][i] - 4.0 * tr->y[1][i] + tr->y[2][i]) / (2.0 * DEFAULT_T_M);
            tr->a[i] = (tr->y[0][i] - 2.0 * tr->y[1][i] + tr->y[2][i])
                       / (DEFAULT_T_M * DEFAULT_T_M);
        } else {
            double d1 = (tr->y[0][i] - tr->y[1][i]) / h1, d2 = (tr->y[1][i] - tr->y[2][i]) / h2;
            double dd = (d1 - d2) / (h1 + h2);
            tr->v[i] = d1 + dd * h1;
            tr->a[i] = 2.0 * dd;
        }
    }
}

/* the fix fmu_bench sets at step k, and the FMU's time then (fmu_bench steps from t_(k-1) by
   t_k - t_(k-1), and the FMU adds the two) */
static void inputsAt(long k, double y[3], double *yTime, double *time) {
    double previous = (double)(k - 1) * 1e-3, in[4];
    benchFix(k, in);
    y[0] = in[0];
    y[1] = in[1];
    y[2] = in[2];
    *yTime = in[3];
    *time = k == 0 ? 0.0 : previous + ((double)k * 1e-3 - previous);
}

/* one control step: a new fix every FIX_EVERY steps, the OPA prediction, V of every cell */
static void plainStep(const Tables *tb, Track *tr, long k, double V[]) {
    double y[3], yTime, time, r[3], T_A;
    inputsAt(k, y, &yTime, &time);
    if (k % FIX_EVERY == 0) {
        observe(tr, y, yTime);
    }
    T_A = (time - tr->t[0]) + DEFAULT_T_D_HAT;
    T_A = T_A <= DEFAULT_HORIZON ? T_A : DEFAULT_HORIZON;
    for (int i = 0; i < 3; i++) {
        r[i] = tr->y[0][i] + tr->v[i] * T_A + 0.5 * tr->a[i] * T_A * T_A;
    }
    const double k0 = tb->k0, scale = tb->scale, last = (double)(tb->L - 1);
    const double *cells = tb->cells3, *distTx = tb->distTx, *lut = tb->lut;
    for (size_t i = 0; i < tb->cells; i++) {
        const double *c = cells + 3 * i;
        double d0 = r[0] - c[0], d1 = r[1] - c[1], d2 = r[2] - c[2];
        double distRx = sqrt((d0 * d0 + d1 * d1) + d2 * d2);
        double phi = fmod(k0 * (distTx[i] + distRx) + PI, TWO_PI) - PI;
        double bin = floor((phi + PI) * scale);
        bin = bin < 0.0 ? 0.0 : bin > last ? last : bin;
        V[i] = lut[(size_t)bin];
    }
}

static uint64_t fnv1a(const double *v, size_t n) {
    const unsigned char *p = (const unsigned char *)v;
    uint64_t h = 14695981039346656037ULL;
    for (size_t i = 0; i < n * sizeof(double); i++) {
        h = (h ^ p[i]) * 1099511628211ULL;
    }
    return h;
}

static int setUpTables(const char *lutPath, size_t M, size_t N, Tables *tb) {
    static const double rTx[3] = DEFAULT_R_TX, axisM[3] = DEFAULT_RIS_AXIS_M,
                        axisN[3] = DEFAULT_RIS_AXIS_N;
    char message[512];
    RisGeometry g;
    if (lutRead(lutPath, NULL, 0, &tb->L, message, sizeof(message)) != 0
        || !(tb->lut = malloc(tb->L * sizeof(double)))
        || lutRead(lutPath, tb->lut, tb->L, &tb->L, message, sizeof(message)) != 0) {
        fprintf(stderr, "%s\n", message);
        return 1;
    }
    tb->cells = M * N;
    tb->cells3 = malloc(3 * tb->cells * sizeof(double));
    tb->distTx = malloc(tb->cells * sizeof(double));
    if (!tb->cells3 || !tb->distTx) {
        return 1;
    }
    g.cells = tb->cells3;
    geometryInit(&g, M, N, DEFAULT_FREQUENCY, axisM, axisN);
    cellDistances(&g, rTx, tb->distTx);
    tb->k0 = g.k0;
    tb->scale = (double)tb->L / TWO_PI;     /* the FMU's and the reference's bin scale */
    return 0;
}

/* the FMU beside the loop for `steps` steps: the number of steps whose V differ, -1 if the
   FMU could not be run */
static long compareWithFmu(const char *folder, const Tables *tb, fmi3UInt64 M, fmi3UInt64 N,
                           long steps) {
    char uri[4096];
    void *library = benchLoad(folder, "RISController", uri);
    fmi3ValueReference vrSize[2] = {vr_M, vr_N}, vrIn[2] = {vr_y, vr_y_time};
    fmi3ValueReference vrOut[2] = {vr_r_hat, vr_V}, vrMode = vr_mode;
    fmi3UInt64 size[2] = {M, N};
    fmi3Int64 mode = ModeOpa;
    fmi3Instance instance;
    double *out = malloc((tb->cells + 3) * sizeof(double)), *V = malloc(tb->cells * sizeof(double));
    double in[4], t = 0.0;
    Track tr;
    long mismatched = 0;
    memset(&tr, 0, sizeof(tr));
    if (!library || !out || !V) {
        return -1;
    }
    if (!(instance = benchInstance(library, uri, "plain_step", vrSize, size, vrMode, mode, NULL,
                                   NULL))) {
        return -1;
    }
    for (long k = 0; k < steps; k++) {
        fmi3Boolean event, terminate, early;
        double next = (double)(k + 1) * 1e-3, time;
        inputsAt(k, in, in + 3, &time);
        if (F(fmi3SetFloat64)(instance, vrIn, 2, in, 4) != fmi3OK
            || F(fmi3GetFloat64)(instance, vrOut, 2, out, tb->cells + 3) != fmi3OK
            || F(fmi3DoStep)(instance, t, next - t, fmi3True, &event, &terminate, &early, &t)
               != fmi3OK) {
            return -1;
        }
        t = next;
        plainStep(tb, &tr, k, V);
        mismatched += memcmp(V, out + 3, tb->cells * sizeof(double)) != 0;
    }
    F(fmi3FreeInstance)(instance);
    free(out);
    free(V);
    dlclose(library);
    return mismatched;
}

int main(int argc, char *argv[]) {
    char lutPath[4096];
    struct stat st;
    Tables tb;
    Track tr;
    double runs[64], *V;
    long steps, repeats, k = 0, checked = 0, mismatched = -1;
    size_t M, N;
    int isFolder;

    if (argc != 6 || (M = strtoull(argv[2], NULL, 10)) < 1 || (N = strtoull(argv[3], NULL, 10)) < 1
        || M > MAX_CELLS_PER_AXIS || N > MAX_CELLS_PER_AXIS || M * N > MAX_CELLS
        || (steps = atol(argv[4])) < 1 || (repeats = atol(argv[5])) < 1 || repeats > 64) {
        fprintf(stderr, "usage: %s <extracted FMI 3 FMU folder | LUT file> M N steps "
                "repeats(1-64)\n", argv[0]);
        return 2;
    }
    isFolder = stat(argv[1], &st) == 0 && S_ISDIR(st.st_mode);
    snprintf(lutPath, sizeof(lutPath), isFolder ? "%s/resources/" LUT_FILE_NAME : "%s", argv[1]);
    if (setUpTables(lutPath, M, N, &tb) != 0 || !(V = malloc(tb.cells * sizeof(double)))) {
        return 1;
    }
    if (isFolder) {
        checked = steps * repeats < CHECK_STEPS ? steps * repeats : CHECK_STEPS;
        if ((mismatched = compareWithFmu(argv[1], &tb, M, N, checked)) < 0) {
            fprintf(stderr, "could not run the FMU in %s beside the loop\n", argv[1]);
            return 1;
        }
        if (mismatched) {
            fprintf(stderr, "V differs from the FMU's in %ld of %ld steps\n", mismatched, checked);
        }
    }
    memset(&tr, 0, sizeof(tr));
    for (long r = 0; r < repeats; r++) {
        struct timespec start, end;
        clock_gettime(CLOCK_MONOTONIC, &start);
        for (long i = 0; i < steps; i++, k++) {
            plainStep(&tb, &tr, k, V);
        }
        clock_gettime(CLOCK_MONOTONIC, &end);
        runs[r] = 1e6 * benchSeconds(&start, &end) / (double)steps;
    }
    printf("{\"M\": %zu, \"N\": %zu, \"steps\": %ld, \"runs_us\": [", M, N, steps);
    for (long r = 0; r < repeats; r++) {
        printf("%s%.4f", r ? ", " : "", runs[r]);
    }
    qsort(runs, (size_t)repeats, sizeof(double), benchCompare);
    printf("], \"us_per_step\": %.4f, \"v_hash\": \"%016llx\", \"v_checked_steps\": %ld, ",
           runs[repeats / 2], (unsigned long long)fnv1a(V, tb.cells), checked);
    if (isFolder) {
        printf("\"v_mismatched_steps\": %ld, \"v_identical\": %s}\n", mismatched,
               mismatched ? "false" : "true");
    } else {
        printf("\"v_mismatched_steps\": null, \"v_identical\": null}\n");
    }
    free(V);
    return 0;
}
