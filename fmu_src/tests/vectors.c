/* Replays the shared test vectors the FMU ships as its reference output
   (extra/io.github.ris-predictive-control/vectors/ *.csv, written by the Python reference
   controller; format in that folder's README.txt): for naive, OPS and OPA every step's r_hat,
   r_hat_std, T_A, valid, Warning status and the CRC-32 of V must be equal, bit for bit; for the
   Kalman modes r_hat and r_hat_std to VECTOR_TOLERANCE and T_A, valid and the status exactly
   (a V that differs is counted and reported: a phase on a LUT bin edge may take either bin). */

#include <dirent.h>
#include <stdint.h>

#include "harness.h"

#define VECTOR_DIR "extra/io.github.ris-predictive-control/vectors"
#define LINE_SIZE 1024
#define COLUMNS 15
#define VECTOR_TOLERANCE 1e-9   /* absolute and relative, as tests/vectors/generate.py */
#define REALS 5

/* CRC-32 (reflected polynomial 0xEDB88320, as zlib) of the values as binary64 little-endian */
static uint32_t crc32OfDoubles(const double values[], size_t n) {
    uint32_t crc = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; i++) {
        uint64_t bits;
        memcpy(&bits, &values[i], sizeof(bits));
        for (int byte = 0; byte < 8; byte++) {
            crc ^= (uint32_t)((bits >> (8 * byte)) & 0xFFu);
            for (int bit = 0; bit < 8; bit++) {
                crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
            }
        }
    }
    return crc ^ 0xFFFFFFFFu;
}

static int modeNumber(const char *name) {
    static const char *const names[] = {"naive", "ops", "opa", "kf-cv", "kf-ca", "imm",
                                        "adaptive"};
    for (int i = 0; i < 7; i++) {
        if (strcmp(name, names[i]) == 0) {
            return i + 1;
        }
    }
    return 0;
}

/* "# parameters: mode=ops T_M=0.1 ..." -> mode and the real parameters; returns 0 if malformed */
static int readParameters(char *line, int *mode, RealParameter reals[REALS]) {
    static const struct { const char *name; unsigned int vr; } names[REALS] = {
        {"T_M", vr_T_M}, {"t_d_hat", vr_t_d_hat}, {"horizon", vr_horizon},
        {"outlier_gate", vr_outlier_gate}, {"sigma_n", vr_sigma_n}};
    int found = 0;
    *mode = 0;
    if (strncmp(line, "# parameters:", 13) != 0) {
        return 0;
    }
    for (char *item = strtok(line + 13, " \n"); item; item = strtok(NULL, " \n")) {
        char *value = strchr(item, '=');
        if (!value) {
            return 0;
        }
        *value++ = '\0';
        if (strcmp(item, "mode") == 0) {
            *mode = modeNumber(value);
        }
        for (int i = 0; i < REALS; i++) {
            if (strcmp(item, names[i].name) == 0) {
                reals[i].vr = names[i].vr;
                reals[i].value = strtod(value, NULL);
                found |= 1 << i;
            }
        }
    }
    return *mode != 0 && found == (1 << REALS) - 1;
}

static int readRow(char *line, double row[COLUMNS]) {
    char *end = line;
    for (int i = 0; i < COLUMNS; i++) {
        row[i] = strtod(end, &end);
        if (*end != (i + 1 < COLUMNS ? ',' : '\n') && !(i + 1 == COLUMNS && *end == '\0')) {
            return 0;
        }
        end++;
    }
    return 1;
}

/* one control step of the vector: set y, y_time; read the outputs; doStep. got: r_hat, T_A,
   valid, warning, r_hat_std */
static int replayStep(Harness *h, const double row[COLUMNS], double h_step, double got[9]) {
    double out[4 + HARNESS_CELLS];
    int status, valid;
    if (h->version == 2) {
        fmi2ValueReference vrIn[4] = {vr_y, vr_y + 1, vr_y + 2, vr_y_time}, vrValid = vr_valid;
        fmi2ValueReference vrStd[3] = {vr_r_hat_std, vr_r_hat_std + 1, vr_r_hat_std + 2};
        fmi2Boolean b = fmi2False;
        F2(fmi2SetReal)(h->instance, vrIn, 4, row + 1);
        status = F2(fmi2GetReal)(h->instance, h->outVr, h->nOutVr, out);
        F2(fmi2GetReal)(h->instance, vrStd, 3, got + 6);
        F2(fmi2GetBoolean)(h->instance, &vrValid, 1, &b);
        valid = b == fmi2True;
        F2(fmi2DoStep)(h->instance, row[0], h_step, fmi2True);
    } else {
        fmi3ValueReference vrIn[2] = {vr_y, vr_y_time}, vrValid = vr_valid, vrStd = vr_r_hat_std;
        fmi3Boolean b = fmi3False, event, terminate, early;
        fmi3Float64 last;
        F3(fmi3SetFloat64)(h->instance, vrIn, 2, row + 1, 4);
        status = F3(fmi3GetFloat64)(h->instance, h->outVr, h->nOutVr, out, 4 + h->cells);
        F3(fmi3GetFloat64)(h->instance, &vrStd, 1, got + 6, 3);
        F3(fmi3GetBoolean)(h->instance, &vrValid, 1, &b, 1);
        valid = b == fmi3True;
        F3(fmi3DoStep)(h->instance, row[0], h_step, fmi3True, &event, &terminate, &early,
                       &last);
    }
    memcpy(got, out, 4 * sizeof(double));        /* r_hat, T_A */
    got[4] = valid;
    got[5] = status == 1;                        /* fmi2Warning == fmi3Warning == 1 */
    return crc32OfDoubles(out + 4, h->cells) == (uint32_t)row[11];
}

static int withinTolerance(double got, double expected) {
    return fabs(got - expected) <= VECTOR_TOLERANCE + VECTOR_TOLERANCE * fabs(expected);
}

/* the step's outputs are as the mode's rule demands (V aside) */
static int sameOutputs(int mode, const double got[9], const double row[COLUMNS]) {
    const int exact = mode <= 3;
    int same = 1;
    for (int i = 0; i < 3; i++) {
        same &= exact ? got[i] == row[5 + i] && got[6 + i] == row[12 + i]
                      : withinTolerance(got[i], row[5 + i])
                            && withinTolerance(got[6 + i], row[12 + i]);
    }
    for (int i = 3; i < 6; i++) {
        same &= got[i] == row[5 + i];    /* T_A, valid, warning */
    }
    return same;
}

static long replayFile(Harness *h, const char *dir, const char *path, long *steps,
                       long *vDiffer) {
    char line[LINE_SIZE];
    double row[COLUMNS], next[COLUMNS], got[9];
    RealParameter reals[REALS] = {{0, 0.0}, {0, 0.0}, {0, 0.0}, {0, 0.0}, {0, 0.0}};
    int mode = 0, haveNext;
    long mismatches = 0;
    FILE *file = fopen(path, "r");

    CHECK(file != NULL, "cannot open %s", path);
    if (!file) {
        return 1;
    }
    if (!(fgets(line, sizeof(line), file) && fgets(line, sizeof(line), file)
          && readParameters(line, &mode, reals) && fgets(line, sizeof(line), file)
          && strncmp(line, "time,", 5) == 0)) {
        CHECK(0, "%s: no parameter or header line", path);
        fclose(file);
        return 1;
    }
    CHECK(instantiateWith(h, dir, "vectors", mode, NULL, 30, 30, reals, REALS),
          "%s: instantiate", path);
    haveNext = fgets(line, sizeof(line), file) && readRow(line, next);
    while (haveNext) {
        memcpy(row, next, sizeof(row));
        haveNext = fgets(line, sizeof(line), file) && readRow(line, next);
        int vOk = replayStep(h, row, haveNext ? next[0] - row[0] : T_STEP, got);
        int same = sameOutputs(mode, got, row) && (vOk || mode > 3);
        *vDiffer += !vOk;
        if (!same && mismatches++ == 0) {
            fprintf(stderr, "%s, t = %.17g s: got r_hat (%.17g, %.17g, %.17g), T_A %.17g, "
                    "valid %g, warning %g, r_hat_std (%.17g, %.17g, %.17g)%s\n", path, row[0],
                    got[0], got[1], got[2], got[3], got[4], got[5], got[6], got[7], got[8],
                    vOk ? "" : ", V differs");
        }
        (*steps)++;
    }
    fclose(file);
    freeInstance(h);
    return mismatches;
}

void checkVectors(Harness *h, const char *dir) {
    char folder[4096], path[8192];
    long cases = 0, steps = 0, mismatches = 0, vDiffer = 0;
    struct dirent *entry;
    DIR *d;

    snprintf(folder, sizeof(folder), "%s/%s", dir, VECTOR_DIR);
    d = opendir(folder);
    CHECK(d != NULL, "no test vectors in %s", folder);
    if (!d) {
        return;
    }
    quiet = 1;                                   /* the bad-input cases log warnings */
    while ((entry = readdir(d)) != NULL) {
        size_t n = strlen(entry->d_name);
        if (n > 4 && strcmp(entry->d_name + n - 4, ".csv") == 0) {
            snprintf(path, sizeof(path), "%s/%s", folder, entry->d_name);
            mismatches += replayFile(h, dir, path, &steps, &vDiffer);
            cases++;
        }
    }
    closedir(d);
    quiet = 0;
    CHECK(cases >= 10 && mismatches == 0, "test vectors: %ld cases, %ld steps, %ld differ", cases,
          steps, mismatches);
    printf("test vectors: %ld cases, %ld steps, %ld steps differ (V at %ld Kalman steps)\n",
           cases, steps, mismatches, vDiffer);
}
