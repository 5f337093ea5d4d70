#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L   /* stat() */
#endif

#include <ctype.h>
#include <locale.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sys/stat.h>

#include "constants.h"
#include "lut.h"
#include "phase.h"

/* only a regular file is opened: a FIFO or a device would block or never end */
static int isRegularFile(const char *path) {
#if defined(_WIN32)
    struct _stat st;
    return _stat(path, &st) == 0 && (st.st_mode & _S_IFMT) == _S_IFREG;
#else
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
#endif
}

#define LINE_SIZE 512

RIS_CLONES static void lutBins(const PhaseLut *lut, const double phi[], int32_t bins[],
                               size_t count) {
    risPhaseBins(phi, count, lut->L, bins);
}

/* the voltage of each phase: bins with vectors, voltages with scalar loads (phase.h) */
void lutVoltages(const PhaseLut *lut, const double phi[], double V[], size_t count) {
    int32_t bins[RIS_BIN_BLOCK];
    for (size_t start = 0; start < count; start += RIS_BIN_BLOCK) {
        size_t n = count - start < RIS_BIN_BLOCK ? count - start : RIS_BIN_BLOCK;
        lutBins(lut, phi + start, bins, n);
        for (size_t i = 0; i < n; i++) {
            V[start + i] = lut->voltages[bins[i]];
        }
    }
}

static char *trim(char *s) {
    char *end = s + strlen(s);
    while (isspace((unsigned char)*s)) {
        s++;
    }
    while (end > s && isspace((unsigned char)end[-1])) {
        *--end = '\0';
    }
    return s;
}

/* strtod with '.' as the decimal separator whatever the host's locale */
static int parseNumber(char *field, double *value) {
    const char point = localeconv()->decimal_point[0];
    char *end;
    field = trim(field);
    if (*field == '\0' || strpbrk(field, "xX")) {
        return 0;
    }
    if (point != '.') {
        for (char *c = field; *c; c++) {
            if (*c == '.') {
                *c = point;
            }
        }
    }
    *value = strtod(field, &end);
    return *end == '\0';
}

static int fail(FILE *file, char *message, size_t size, const char *path, size_t line,
                const char *what) {
    if (line > 0) {
        snprintf(message, size, "%s, line %zu: %s", path, line, what);
    } else {
        snprintf(message, size, "%s: %s", path, what);
    }
    if (file) {
        fclose(file);
    }
    return 1;
}

/* Reads the LUT file at path. With voltages == NULL it only counts the bins (into *L) and
   checks the syntax; otherwise it stores up to capacity voltages and checks the grid. Returns 0
   on success, else 1 with a description in message. */
int lutRead(const char *path, double voltages[], size_t capacity, size_t *L, char *message,
            size_t messageSize) {
    char buffer[LINE_SIZE];
    char what[LINE_SIZE + 96];
    size_t line = 0, count = 0;
    int header = 0;
    FILE *file;

    if (!isRegularFile(path)) {
        return fail(NULL, message, messageSize, path, 0,
                    "no such file, or not a regular file (a folder, a FIFO or a device)");
    }
    file = fopen(path, "r");
    if (!file) {
        return fail(NULL, message, messageSize, path, 0, "cannot open the file");
    }
    while (fgets(buffer, sizeof(buffer), file)) {
        char *s, *comma;
        double phase, voltage;
        line++;
        if (!strchr(buffer, '\n') && !feof(file)) {
            return fail(file, message, messageSize, path, line, "line too long");
        }
        s = trim(buffer);
        if (*s == '\0' || *s == '#') {
            continue;
        }
        if (!header) {
            char *out = s;
            for (char *c = s; *c; c++) {
                if (*c != ' ') {
                    *out++ = *c;
                }
            }
            *out = '\0';
            if (strcmp(s, LUT_HEADER) != 0) {
                return fail(file, message, messageSize, path, line,
                            "expected the header line '" LUT_HEADER "'");
            }
            header = 1;
            continue;
        }
        comma = strchr(s, ',');
        snprintf(what, sizeof(what), "expected 2 finite numbers 'phase_rad,voltage_V', got '%s'",
                 s);
        if (!comma || strchr(comma + 1, ',')) {
            return fail(file, message, messageSize, path, line, what);
        }
        *comma = '\0';
        if (!parseNumber(s, &phase) || !parseNumber(comma + 1, &voltage) || !isfinite(phase)
            || !isfinite(voltage)) {
            return fail(file, message, messageSize, path, line, what);
        }
        if (voltage < 0.0) {
            return fail(file, message, messageSize, path, line, "negative voltage");
        }
        if (count >= LUT_MAX_BINS) {
            return fail(file, message, messageSize, path, line, "more than 2^24 bins");
        }
        if (voltages) {
            double centre;
            if (count >= capacity) {
                return fail(file, message, messageSize, path, line, "the file changed while read");
            }
            centre = -PI + ((double)count + 0.5) * (TWO_PI / (double)capacity);
            if (!(fabs(phase - centre) <= LUT_GRID_TOLERANCE)) {
                snprintf(what, sizeof(what), "bin %zu centre %.17g rad is not on the uniform "
                         "grid of %zu bins (expected %.17g rad)", count, phase, capacity, centre);
                return fail(file, message, messageSize, path, line, what);
            }
            voltages[count] = voltage;
        }
        count++;
    }
    if (ferror(file)) {
        return fail(file, message, messageSize, path, 0, "read error");
    }
    fclose(file);
    if (!header) {
        return fail(NULL, message, messageSize, path, 0,
                    "expected the header line '" LUT_HEADER "'");
    }
    if (count < 2) {
        snprintf(what, sizeof(what), "needs at least 2 data lines, found %zu", count);
        return fail(NULL, message, messageSize, path, 0, what);
    }
    if (voltages && count != capacity) {
        return fail(NULL, message, messageSize, path, 0, "the file changed while read");
    }
    *L = count;
    return 0;
}
