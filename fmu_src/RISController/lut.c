#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L   /* stat() */
#endif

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

/* 1 and its size if path names a regular file, else 0: a FIFO or a device would block or
   never end */
static int regularFileSize(const char *path, unsigned long long *size) {
#if defined(_WIN32)
    struct _stat64 st;
    if (_stat64(path, &st) != 0 || (st.st_mode & _S_IFMT) != _S_IFREG) {
        return 0;
    }
#else
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) {
        return 0;
    }
#endif
    *size = (unsigned long long)st.st_size;
    return 1;
}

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

#define QUOTED 60    /* bytes of a bad line quoted in its message */

typedef struct {
    FILE *file;
    size_t number;                    /* of the line read last, from 1 */
    size_t length;                    /* of text, in bytes */
    char text[LUT_MAX_LINE + 2];      /* the line without its end (room for a CR), NUL-ended */
} LineReader;

/* The next line (split at LF, the CR of a CR LF dropped) into r->text: 1, or 0 at the end of
   the file, -1 with the problem in what. */
static int readLine(LineReader *r, char *what, size_t size) {
    size_t n = 0;
    int c;
    r->number++;
    while ((c = getc(r->file)) != EOF && c != '\n' && n <= LUT_MAX_LINE) {
        r->text[n++] = (char)c;
    }
    if (c == EOF && ferror(r->file)) {
        snprintf(what, size, "read error");
        return -1;
    }
    if (c == EOF && n == 0) {
        r->number--;
        return 0;
    }
    if (c == '\n' && n > 0 && r->text[n - 1] == '\r') {
        n--;
    }
    if (n > LUT_MAX_LINE) {
        snprintf(what, size, "longer than %d bytes (the LUT format's limit)", LUT_MAX_LINE);
        return -1;
    }
    r->text[n] = '\0';
    r->length = n;
    return 1;
}

/* the length of the well-formed UTF-8 sequence at s (as Python's decoder: no overlong forms,
   no surrogates, at most U+10FFFF), 0 if it is malformed */
static size_t utf8Length(const unsigned char *s, size_t n) {
    unsigned char low = 0x80, high = 0xBF;
    size_t length;
    if (s[0] < 0x80) {
        return 1;
    }
    if (s[0] >= 0xC2 && s[0] <= 0xDF) {
        length = 2;
    } else if (s[0] >= 0xE0 && s[0] <= 0xEF) {
        length = 3;
        low = s[0] == 0xE0 ? 0xA0 : 0x80;
        high = s[0] == 0xED ? 0x9F : 0xBF;
    } else if (s[0] >= 0xF0 && s[0] <= 0xF4) {
        length = 4;
        low = s[0] == 0xF0 ? 0x90 : 0x80;
        high = s[0] == 0xF4 ? 0x8F : 0xBF;
    } else {
        return 0;
    }
    if (n < length || s[1] < low || s[1] > high) {
        return 0;
    }
    for (size_t i = 2; i < length; i++) {
        if ((s[i] & 0xC0) != 0x80) {
            return 0;
        }
    }
    return length;
}

/* any line: UTF-8 without control characters (tab allowed); 0 with the problem in what */
static int checkText(const LineReader *r, char *what, size_t size) {
    const unsigned char *s = (const unsigned char *)r->text;
    for (size_t i = 0; i < r->length;) {
        size_t length = utf8Length(s + i, r->length - i);
        if ((s[i] < 0x20 && s[i] != '\t') || s[i] == 0x7F) {
            snprintf(what, size, "control character 0x%02X (only tab is allowed in a line; "
                     "lines end with LF or CR LF)", s[i]);
            return 0;
        }
        if (length == 0) {
            snprintf(what, size, "not UTF-8 text (byte %zu of the line)", i + 1);
            return 0;
        }
        i += length;
    }
    return 1;
}

static int isBlank(char c) {
    return c == ' ' || c == '\t';
}

static int isDigit(char c) {
    return c >= '0' && c <= '9';
}

static char *trim(char *s) {
    char *end = s + strlen(s);
    while (isBlank(*s)) {
        s++;
    }
    while (end > s && isBlank(end[-1])) {
        *--end = '\0';
    }
    return s;
}

/* [+-] (digits [. [digits]] | . digits) [(e | E) [+-] digits], ASCII only: the decimal numbers
   Python's float() and strtod() both read, and read alike */
static int isDecimal(const char *s) {
    int digits = 0;
    if (*s == '+' || *s == '-') {
        s++;
    }
    for (; isDigit(*s); s++) {
        digits++;
    }
    if (*s == '.') {
        for (s++; isDigit(*s); s++) {
            digits++;
        }
    }
    if (digits == 0) {
        return 0;
    }
    if (*s == 'e' || *s == 'E') {
        s++;
        if (*s == '+' || *s == '-') {
            s++;
        }
        if (!isDigit(*s)) {
            return 0;
        }
        while (isDigit(*s)) {
            s++;
        }
    }
    return *s == '\0';
}

/* a field (blanks around it allowed) -> a finite number, with '.' as the decimal separator
   whatever the host's locale */
static int parseNumber(char *field, double *value) {
    const char point = localeconv()->decimal_point[0];
    field = trim(field);
    if (!isDecimal(field)) {
        return 0;
    }
    if (point != '.') {
        for (char *c = field; *c; c++) {
            if (*c == '.') {
                *c = point;
            }
        }
    }
    *value = strtod(field, NULL);
    return isfinite(*value);
}

/* the header line with its blanks removed must be LUT_HEADER */
static int isHeader(const char *s) {
    const char *h = LUT_HEADER;
    for (; *s; s++) {
        if (!isBlank(*s) && *s != *h++) {
            return 0;
        }
    }
    return *h == '\0';
}

/* the start of a bad line, for its message: printable ASCII, the rest as '?' */
static void quote(const char *s, char *out, size_t size) {
    size_t n = 0;
    while (s[n] && n < QUOTED && n + 4 < size) {
        out[n] = s[n] >= ' ' && s[n] <= '~' ? s[n] : '?';
        n++;
    }
    snprintf(out + n, size - n, "%s", s[n] ? "..." : "");
}

/* a data line -> phase, voltage; 0 with the problem in what */
static int parseRow(char *s, double *phase, double *voltage, char *what, size_t size) {
    char *comma = strchr(s, ',');
    char excerpt[QUOTED + 4];
    quote(trim(s), excerpt, sizeof(excerpt));
    if (!comma || strchr(comma + 1, ',')) {
        snprintf(what, size, "expected 2 finite numbers 'phase_rad,voltage_V', got '%s'",
                 excerpt);
        return 0;
    }
    *comma = '\0';
    if (!parseNumber(s, phase) || !parseNumber(comma + 1, voltage)) {
        snprintf(what, size, "expected 2 finite numbers 'phase_rad,voltage_V', got '%s'",
                 excerpt);
        return 0;
    }
    if (*voltage < 0.0) {
        snprintf(what, size, "negative voltage");
        return 0;
    }
    return 1;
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

/* a UTF-8 byte-order mark at the start of the file is skipped */
static void skipByteOrderMark(FILE *file) {
    unsigned char bom[3];
    if (fread(bom, 1, 3, file) != 3 || memcmp(bom, "\xEF\xBB\xBF", 3) != 0) {
        rewind(file);
    }
}

/* Reads the LUT file at path (its format and limits: docs/fmu.md, "The LUT file"; the same as
   controller/lut.py's read_lut). With voltages == NULL it only counts the bins (into *L) and
   checks the syntax; otherwise it stores up to capacity voltages and checks the grid. Returns 0
   on success, else 1 with a description naming the file and line in message. */
int lutRead(const char *path, double voltages[], size_t capacity, size_t *L, char *message,
            size_t messageSize) {
    LineReader r;
    char what[160];
    size_t count = 0;
    int header = 0, status;
    unsigned long long size = 0;

    if (!regularFileSize(path, &size)) {
        return fail(NULL, message, messageSize, path, 0,
                    "no such file, or not a regular file (a folder, a FIFO or a device)");
    }
    if (size > LUT_MAX_FILE_SIZE) {
        snprintf(what, sizeof(what), "larger than %d bytes (the LUT format's limit)",
                 LUT_MAX_FILE_SIZE);
        return fail(NULL, message, messageSize, path, 0, what);
    }
    r.file = fopen(path, "rb");
    r.number = 0;
    if (!r.file) {
        return fail(NULL, message, messageSize, path, 0, "cannot open the file");
    }
    skipByteOrderMark(r.file);
    while ((status = readLine(&r, what, sizeof(what))) == 1) {
        double phase, voltage;
        char *s = r.text;
        if (!checkText(&r, what, sizeof(what))) {
            return fail(r.file, message, messageSize, path, r.number, what);
        }
        while (isBlank(*s)) {
            s++;
        }
        if (*s == '\0' || *s == '#') {
            continue;
        }
        if (!header) {
            if (!isHeader(s)) {
                return fail(r.file, message, messageSize, path, r.number,
                            "expected the header line '" LUT_HEADER "'");
            }
            header = 1;
            continue;
        }
        if (!parseRow(s, &phase, &voltage, what, sizeof(what))) {
            return fail(r.file, message, messageSize, path, r.number, what);
        }
        if (count >= LUT_MAX_BINS) {
            snprintf(what, sizeof(what), "more than %d bins", LUT_MAX_BINS);
            return fail(r.file, message, messageSize, path, r.number, what);
        }
        if (voltages) {
            double centre;
            if (count >= capacity) {
                return fail(r.file, message, messageSize, path, r.number,
                            "the file changed while read");
            }
            centre = -PI + ((double)count + 0.5) * (TWO_PI / (double)capacity);
            if (!(fabs(phase - centre) <= LUT_GRID_TOLERANCE)) {
                snprintf(what, sizeof(what), "bin %zu centre %.17g rad is not on the uniform "
                         "grid of %zu bins (expected %.17g rad)", count, phase, capacity, centre);
                return fail(r.file, message, messageSize, path, r.number, what);
            }
            voltages[count] = voltage;
        }
        count++;
    }
    if (status < 0) {
        return fail(r.file, message, messageSize, path, r.number, what);
    }
    fclose(r.file);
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
