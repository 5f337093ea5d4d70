/* Replays the shared test vectors the FMU ships as its reference output
   (extra/io.github.ris-predictive-control/vectors/ *.csv, written by the Python reference
   controller; format in that folder's README.txt): for naive, OPS and OPA every step's r_hat,
   r_hat_std, T_A, valid, Warning status and the CRC-32 of V must be equal, bit for bit; for the
   Kalman modes r_hat and r_hat_std to VECTOR_TOLERANCE and T_A, valid and the status exactly
   (a V that differs is counted and reported: a phase on a LUT bin edge may take either bin).
   A TDMA case (tdma-*.csv: K UEs, the ue input) also sets every UE's inputs and ue, and checks
   ue_served exactly. */

#include <dirent.h>
#include <stdint.h>

#include "harness.h"

#define VECTOR_DIR "extra/io.github.ris-predictive-control/vectors"
#define LINE_SIZE 8192
#define MAX_COLUMNS (13 + 4 * MAX_UES)
#define VECTOR_TOLERANCE 1e-9   /* absolute and relative, as tests/vectors/generate.py */
#define REALS 6                 /* T_M, t_d_hat, horizon, outlier_gate, sigma_n and slot */

/* where a case's columns are: a single-UE case has no ue and ue_served (-1) */
typedef struct {
    int K, columns;
    int ue, y, yTime, ueServed, rHat, TA, valid, warning, crc, std;
} Layout;

static Layout singleUeLayout(void) {
    return (Layout){1, 15, -1, 1, 4, -1, 5, 8, 9, 10, 11, 12};
}

/* time, ue, y (K x 3), y_time (K), ue_served, then the outputs as in a single-UE case */
static Layout tdmaLayout(int K) {
    const int out = 3 + 4 * K;
    return (Layout){K, out + 10, 1, 2, 2 + 3 * K, 2 + 4 * K, out, out + 3, out + 4, out + 5,
                    out + 6, out + 7};
}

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

/* "# parameters: mode=ops T_M=0.1 ... [K=3 slot=0.02 switch_ahead=1]" -> mode, the real
   parameters (*nReals of them: slot only in a TDMA case), K (0: a single-UE case) and
   switch_ahead; returns 0 if malformed */
static int readParameters(char *line, int *mode, RealParameter reals[REALS], size_t *nReals,
                          int *K, int *switchAhead) {
    static const struct { const char *name; unsigned int vr; } names[REALS] = {
        {"T_M", vr_T_M}, {"t_d_hat", vr_t_d_hat}, {"horizon", vr_horizon},
        {"outlier_gate", vr_outlier_gate}, {"sigma_n", vr_sigma_n}, {"slot", vr_slot}};
    int found = 0;
    *mode = 0;
    *K = 0;
    *switchAhead = -1;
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
        } else if (strcmp(item, "K") == 0) {
            *K = atoi(value);
        } else if (strcmp(item, "switch_ahead") == 0) {
            *switchAhead = atoi(value);
        }
        for (int i = 0; i < REALS; i++) {
            if (strcmp(item, names[i].name) == 0) {
                reals[i].vr = names[i].vr;
                reals[i].value = strtod(value, NULL);
                found |= 1 << i;
            }
        }
    }
    *nReals = *K ? REALS : REALS - 1;
    return *mode != 0 && found == (1 << *nReals) - 1
           && (*K == 0 ? *switchAhead == -1
                       : *K >= 1 && *K <= MAX_UES && (*switchAhead == 0 || *switchAhead == 1));
}

static int readRow(char *line, int columns, double row[MAX_COLUMNS]) {
    char *end = line;
    for (int i = 0; i < columns; i++) {
        row[i] = strtod(end, &end);
        if (*end != (i + 1 < columns ? ',' : '\n') && !(i + 1 == columns && *end == '\0')) {
            return 0;
        }
        end++;
    }
    return 1;
}

/* FMI 2: every UE's y[k,1..3] and y_time[k]; FMI 3: the arrays y [K, 3] and y_time [K] */
static void setInputs(Harness *h, const Layout *L, const double row[MAX_COLUMNS]) {
    unsigned int vr[4 * MAX_UES];
    double values[4 * MAX_UES];
    size_t n = 0;
    for (int k = 0; k < L->K; k++) {
        for (int i = 0; i < 3; i++) {
            vr[n] = vr_y + (unsigned int)(3 * k + i);
            values[n++] = row[L->y + 3 * k + i];
        }
        vr[n] = vr_y_time + (unsigned int)k;
        values[n++] = row[L->yTime + k];
    }
    if (h->version == 2) {
        F2(fmi2SetReal)(h->instance, vr, n, values);
    } else {
        fmi3ValueReference arrays[2] = {vr_y, vr_y_time};
        memcpy(values, row + L->y, 4 * (size_t)L->K * sizeof(double));   /* y, then y_time */
        F3(fmi3SetFloat64)(h->instance, arrays, 2, values, n);
    }
    if (L->ue >= 0) {
        fmi2ValueReference vrUe = vr_ue;
        if (h->version == 2) {
            fmi2Integer ue = (fmi2Integer)row[L->ue];
            F2(fmi2SetInteger)(h->instance, &vrUe, 1, &ue);
        } else {
            fmi3Int64 ue = (fmi3Int64)row[L->ue];
            F3(fmi3SetInt64)(h->instance, &vrUe, 1, &ue, 1);
        }
    }
}

static double servedUe(Harness *h) {
    fmi2ValueReference vr = vr_ue_served;
    if (h->version == 2) {
        fmi2Integer ue = 0;
        F2(fmi2GetInteger)(h->instance, &vr, 1, &ue);
        return ue;
    } else {
        fmi3Int64 ue = 0;
        F3(fmi3GetInt64)(h->instance, &vr, 1, &ue, 1);
        return (double)ue;
    }
}

/* one control step of the vector: set the inputs; read the outputs; doStep. got: r_hat, T_A,
   valid, warning, r_hat_std, ue_served */
static int replayStep(Harness *h, const Layout *L, const double row[MAX_COLUMNS], double h_step,
                      double got[10]) {
    double out[4 + HARNESS_CELLS];
    int status, valid;
    setInputs(h, L, row);
    if (h->version == 2) {
        fmi2ValueReference vrValid = vr_valid;
        fmi2ValueReference vrStd[3] = {vr_r_hat_std, vr_r_hat_std + 1, vr_r_hat_std + 2};
        fmi2Boolean b = fmi2False;
        status = F2(fmi2GetReal)(h->instance, h->outVr, h->nOutVr, out);
        F2(fmi2GetReal)(h->instance, vrStd, 3, got + 6);
        F2(fmi2GetBoolean)(h->instance, &vrValid, 1, &b);
        valid = b == fmi2True;
    } else {
        fmi3ValueReference vrValid = vr_valid, vrStd = vr_r_hat_std;
        fmi3Boolean b = fmi3False;
        status = F3(fmi3GetFloat64)(h->instance, h->outVr, h->nOutVr, out, 4 + h->cells);
        F3(fmi3GetFloat64)(h->instance, &vrStd, 1, got + 6, 3);
        F3(fmi3GetBoolean)(h->instance, &vrValid, 1, &b, 1);
        valid = b == fmi3True;
    }
    got[9] = servedUe(h);
    if (h->version == 2) {
        F2(fmi2DoStep)(h->instance, row[0], h_step, fmi2True);
    } else {
        fmi3Boolean event, terminate, early;
        fmi3Float64 last;
        F3(fmi3DoStep)(h->instance, row[0], h_step, fmi3True, &event, &terminate, &early,
                       &last);
    }
    memcpy(got, out, 4 * sizeof(double));        /* r_hat, T_A */
    got[4] = valid;
    got[5] = status == 1;                        /* fmi2Warning == fmi3Warning == 1 */
    return crc32OfDoubles(out + 4, h->cells) == (uint32_t)row[L->crc];
}

static int withinTolerance(double got, double expected) {
    return fabs(got - expected) <= VECTOR_TOLERANCE + VECTOR_TOLERANCE * fabs(expected);
}

/* the step's outputs are as the mode's rule demands (V aside) */
static int sameOutputs(int mode, const Layout *L, const double got[10],
                       const double row[MAX_COLUMNS]) {
    const int exact = mode <= 3;
    const int at[4] = {L->TA, L->valid, L->warning, L->ueServed};
    int same = 1;
    for (int i = 0; i < 3; i++) {
        same &= exact ? got[i] == row[L->rHat + i] && got[6 + i] == row[L->std + i]
                      : withinTolerance(got[i], row[L->rHat + i])
                            && withinTolerance(got[6 + i], row[L->std + i]);
    }
    for (int i = 0; i < 3; i++) {
        same &= got[3 + i] == row[at[i]];       /* T_A, valid, warning */
    }
    return same && (L->ueServed < 0 || got[9] == row[at[3]]);
}

static long replayFile(Harness *h, const char *dir, const char *path, long *steps,
                       long *vDiffer) {
    static char line[LINE_SIZE];
    double row[MAX_COLUMNS], next[MAX_COLUMNS], got[10];
    RealParameter reals[REALS];
    size_t nReals = 0;
    int mode = 0, K = 0, switchAhead = -1, haveNext;
    long mismatches = 0;
    Layout L;
    FILE *file = fopen(path, "r");

    CHECK(file != NULL, "cannot open %s", path);
    if (!file) {
        return 1;
    }
    memset(reals, 0, sizeof(reals));
    if (!(fgets(line, sizeof(line), file) && fgets(line, sizeof(line), file)
          && readParameters(line, &mode, reals, &nReals, &K, &switchAhead)
          && fgets(line, sizeof(line), file)
          && strncmp(line, K ? "time,ue," : "time,y1,", 8) == 0)) {
        CHECK(0, "%s: no parameter or header line", path);
        fclose(file);
        return 1;
    }
    L = K ? tdmaLayout(K) : singleUeLayout();
    h->K = (size_t)K;
    h->switchAhead = switchAhead == 1;
    CHECK(instantiateWith(h, dir, "vectors", mode, NULL, 30, 30, reals, nReals),
          "%s: instantiate", path);
    h->K = 0;
    haveNext = fgets(line, sizeof(line), file) && readRow(line, L.columns, next);
    while (haveNext) {
        memcpy(row, next, sizeof(row));
        haveNext = fgets(line, sizeof(line), file) && readRow(line, L.columns, next);
        int vOk = replayStep(h, &L, row, haveNext ? next[0] - row[0] : T_STEP, got);
        int same = sameOutputs(mode, &L, got, row) && (vOk || mode > 3);
        *vDiffer += !vOk;
        if (!same && mismatches++ == 0) {
            fprintf(stderr, "%s, t = %.17g s: got r_hat (%.17g, %.17g, %.17g), T_A %.17g, "
                    "valid %g, warning %g, r_hat_std (%.17g, %.17g, %.17g), ue_served %g%s\n",
                    path, row[0], got[0], got[1], got[2], got[3], got[4], got[5], got[6],
                    got[7], got[8], got[9], vOk ? "" : ", V differs");
        }
        (*steps)++;
    }
    fclose(file);
    freeInstance(h);
    return mismatches;
}

void checkVectors(Harness *h, const char *dir) {
    char folder[4096], path[8192];
    long cases = 0, tdmaCases = 0, steps = 0, mismatches = 0, vDiffer = 0;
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
            tdmaCases += strncmp(entry->d_name, "tdma-", 5) == 0;
        }
    }
    closedir(d);
    quiet = 0;
    CHECK(cases >= 10 && tdmaCases >= 1 && mismatches == 0,
          "test vectors: %ld cases (%ld TDMA), %ld steps, %ld differ", cases, tdmaCases, steps,
          mismatches);
    printf("test vectors: %ld cases (%ld TDMA), %ld steps, %ld steps differ (V at %ld Kalman "
           "steps)\n", cases, tdmaCases, steps, mismatches, vDiffer);
}
