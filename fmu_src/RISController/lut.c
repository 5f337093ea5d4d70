#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "constants.h"
#include "lut.h"
#include "phase.h"
#include "textfile.h"

RIS_CLONES static void lutBins(const PhaseLut *lut, const double *restrict phi,
                               int32_t *restrict bins, size_t count) {
    risPhaseBins(phi, count, lut->L, bins);
}

/* the voltage of each phase: bins with vectors, voltages with scalar loads (phase.h), eight
   independent ones per iteration */
void lutVoltages(const PhaseLut *lut, const double phi[], double V[], size_t count) {
    const double *voltages = lut->voltages;
    int32_t bins[RIS_BIN_BLOCK];
    for (size_t start = 0; start < count; start += RIS_BIN_BLOCK) {
        size_t n = count - start < RIS_BIN_BLOCK ? count - start : RIS_BIN_BLOCK, i = 0;
        double *out = V + start;
        lutBins(lut, phi + start, bins, n);
        for (; i + 8 <= n; i += 8) {
            double v0 = voltages[bins[i]], v1 = voltages[bins[i + 1]];
            double v2 = voltages[bins[i + 2]], v3 = voltages[bins[i + 3]];
            double v4 = voltages[bins[i + 4]], v5 = voltages[bins[i + 5]];
            double v6 = voltages[bins[i + 6]], v7 = voltages[bins[i + 7]];
            out[i] = v0;
            out[i + 1] = v1;
            out[i + 2] = v2;
            out[i + 3] = v3;
            out[i + 4] = v4;
            out[i + 5] = v5;
            out[i + 6] = v6;
            out[i + 7] = v7;
        }
        for (; i < n; i++) {
            out[i] = voltages[bins[i]];
        }
    }
}

static const TextFormat LUT_FORMAT = {"LUT", LUT_MAX_LINE, LUT_MAX_FILE_SIZE};
typedef char lutLinesFitTextFile[LUT_MAX_LINE <= TEXT_MAX_LINE ? 1 : -1];

/* a data line -> phase, voltage; 0 with the problem in what */
static int parseRow(char *s, double *phase, double *voltage, char *what) {
    char *comma = strchr(s, ',');
    char excerpt[TEXT_EXCERPT_SIZE];
    textQuote(s, excerpt);
    if (!comma || strchr(comma + 1, ',')) {
        snprintf(what, TEXT_WHAT_SIZE, "expected 2 finite numbers 'phase_rad,voltage_V', got "
                 "'%s'", excerpt);
        return 0;
    }
    *comma = '\0';
    if (!textParseNumber(s, phase) || !textParseNumber(comma + 1, voltage)) {
        snprintf(what, TEXT_WHAT_SIZE, "expected 2 finite numbers 'phase_rad,voltage_V', got "
                 "'%s'", excerpt);
        return 0;
    }
    if (*voltage < 0.0) {
        snprintf(what, TEXT_WHAT_SIZE, "negative voltage");
        return 0;
    }
    return 1;
}

/* Reads the LUT file at path (its format and limits: docs/fmu.md, "The LUT file"; the same as
   controller/lut.py's read_lut). With voltages == NULL it only counts the bins (into *L) and
   checks the syntax; otherwise it stores up to capacity voltages and checks the grid. Returns 0
   on success, else 1 with a description naming the file and line in message. */
int lutRead(const char *path, double voltages[], size_t capacity, size_t *L, char *message,
            size_t messageSize) {
    TextFile f;
    char what[TEXT_WHAT_SIZE], *s;
    size_t count = 0;
    int header = 0, status;

    if (textOpen(&f, path, &LUT_FORMAT, message, messageSize) != 0) {
        return 1;
    }
    while ((status = textNextLine(&f, &s, what)) == 1) {
        double phase, voltage;
        if (!header) {
            if (!textIsHeader(s, LUT_HEADER)) {
                return textFail(&f, "expected the header line '" LUT_HEADER "'", message,
                                messageSize);
            }
            header = 1;
            continue;
        }
        if (!parseRow(s, &phase, &voltage, what)) {
            return textFail(&f, what, message, messageSize);
        }
        if (count >= LUT_MAX_BINS) {
            snprintf(what, sizeof(what), "more than %d bins", LUT_MAX_BINS);
            return textFail(&f, what, message, messageSize);
        }
        if (voltages) {
            double centre;
            if (count >= capacity) {
                return textFail(&f, "the file changed while read", message, messageSize);
            }
            centre = -PI + ((double)count + 0.5) * (TWO_PI / (double)capacity);
            if (!(fabs(phase - centre) <= LUT_GRID_TOLERANCE)) {
                snprintf(what, sizeof(what), "bin %zu centre %.17g rad is not on the uniform "
                         "grid of %zu bins (expected %.17g rad)", count, phase, capacity, centre);
                return textFail(&f, what, message, messageSize);
            }
            voltages[count] = voltage;
        }
        count++;
    }
    if (status < 0) {
        return textFail(&f, what, message, messageSize);
    }
    if (!header) {
        return textFail(&f, "expected the header line '" LUT_HEADER "'", message, messageSize);
    }
    if (count < 2) {
        snprintf(what, sizeof(what), "needs at least 2 data lines, found %zu", count);
        return textFail(&f, what, message, messageSize);
    }
    if (voltages && count != capacity) {
        return textFail(&f, "the file changed while read", message, messageSize);
    }
    *L = count;
    return 0;
}
