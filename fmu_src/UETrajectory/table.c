#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L   /* stat() */
#endif

#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sys/stat.h>

#include "constants.h"
#include "table.h"

#define QUOTED 60      /* bytes of a bad line quoted in its message */
#define WHAT_SIZE 200  /* the problem of one line */

static const char *const COLUMN_NAMES[TABLE_COLUMNS] = {"t", "x", "y", "z"};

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

typedef struct {
    FILE *file;
    size_t number;                     /* of the line read last, from 1 */
    size_t length;                     /* of text, in bytes */
    char text[TABLE_MAX_LINE + 2];     /* the line without its end (room for a CR), NUL-ended */
} LineReader;

/* The next line (split at LF, the CR of a CR LF dropped) into r->text: 1, or 0 at the end of
   the file, -1 with the problem in what. */
static int readLine(LineReader *r, char *what) {
    size_t n = 0;
    int c;
    r->number++;
    while ((c = getc(r->file)) != EOF && c != '\n' && n <= TABLE_MAX_LINE) {
        r->text[n++] = (char)c;
    }
    if (c == EOF && ferror(r->file)) {
        snprintf(what, WHAT_SIZE, "read error");
        return -1;
    }
    if (c == EOF && n == 0) {
        r->number--;
        return 0;
    }
    if (c == '\n' && n > 0 && r->text[n - 1] == '\r') {
        n--;
    }
    if (n > TABLE_MAX_LINE) {
        snprintf(what, WHAT_SIZE, "longer than %d bytes (the table format's limit)",
                 TABLE_MAX_LINE);
        return -1;
    }
    r->text[n] = '\0';
    r->length = n;
    return 1;
}

/* the length of the well-formed UTF-8 sequence at s (as Python's strict decoder: no overlong
   forms, no surrogates, at most U+10FFFF), 0 if it is malformed */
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
static int checkText(const LineReader *r, char *what) {
    const unsigned char *s = (const unsigned char *)r->text;
    for (size_t i = 0; i < r->length;) {
        size_t length = utf8Length(s + i, r->length - i);
        if ((s[i] < 0x20 && s[i] != '\t') || s[i] == 0x7F) {
            snprintf(what, WHAT_SIZE, "control character 0x%02X (only tab is allowed in a line; "
                     "lines end with LF or CR LF)", s[i]);
            return 0;
        }
        if (length == 0) {
            snprintf(what, WHAT_SIZE, "not UTF-8 text (byte %zu of the line)", i + 1);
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
   Python's float() and strtod() both read, and read alike (no hex, inf or nan) */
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

/* a field (blanks around it allowed) -> a finite number, '.' the decimal separator whatever
   the host's locale */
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

/* the header line with its blanks removed must be TABLE_HEADER */
static int isHeader(const char *s) {
    const char *h = TABLE_HEADER;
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

/* a data line -> its TABLE_COLUMNS numbers; 0 with the problem in what */
static int parseRow(char *s, double row[], char *what) {
    char excerpt[QUOTED + 4];
    char *field = s;
    quote(trim(s), excerpt, sizeof(excerpt));
    for (int i = 0; i < TABLE_COLUMNS; i++) {
        char *comma = strchr(field, ',');
        if ((i < TABLE_COLUMNS - 1) != (comma != NULL)) {
            break;
        }
        if (comma) {
            *comma = '\0';
        }
        if (!parseNumber(field, &row[i])) {
            break;
        }
        if (i == TABLE_COLUMNS - 1) {
            return 1;
        }
        field = comma + 1;
    }
    snprintf(what, WHAT_SIZE, "expected %d finite numbers '" TABLE_HEADER "', got '%s'",
             TABLE_COLUMNS, excerpt);
    return 0;
}

/* a parsed row against the one before it (previous == NULL for the first); 0 with the
   problem in what */
static int checkRow(const double row[], const double *previous, char *what) {
    if (previous && !(row[0] > previous[0])) {
        snprintf(what, WHAT_SIZE, "time %.17g s is not after the previous row's %.17g s (times "
                 "must increase strictly)", row[0], previous[0]);
        return 0;
    }
    for (int i = 1; i < TABLE_COLUMNS; i++) {
        if (!(fabs(row[i]) <= MAX_COORDINATE)) {
            snprintf(what, WHAT_SIZE, "%s = %.17g m is beyond +/- %g m", COLUMN_NAMES[i], row[i],
                     MAX_COORDINATE);
            return 0;
        }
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

int tableRead(const char *path, double rows[], size_t capacity, size_t *count, char *message,
              size_t messageSize) {
    LineReader r;
    char what[WHAT_SIZE];
    double row[TABLE_COLUMNS], previous[TABLE_COLUMNS] = {0.0, 0.0, 0.0, 0.0};
    size_t n = 0;
    int header = 0, status;
    unsigned long long size = 0;

    if (!regularFileSize(path, &size)) {
        return fail(NULL, message, messageSize, path, 0,
                    "no such file, or not a regular file (a folder, a FIFO or a device)");
    }
    if (size > TABLE_MAX_FILE_SIZE) {
        snprintf(what, sizeof(what), "larger than %d bytes (the table format's limit)",
                 TABLE_MAX_FILE_SIZE);
        return fail(NULL, message, messageSize, path, 0, what);
    }
    r.file = fopen(path, "rb");
    r.number = 0;
    if (!r.file) {
        return fail(NULL, message, messageSize, path, 0, "cannot open the file");
    }
    skipByteOrderMark(r.file);
    while ((status = readLine(&r, what)) == 1) {
        char *s = r.text;
        if (!checkText(&r, what)) {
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
                            "expected the header line '" TABLE_HEADER "'");
            }
            header = 1;
            continue;
        }
        if (!parseRow(s, row, what) || !checkRow(row, n > 0 ? previous : NULL, what)) {
            return fail(r.file, message, messageSize, path, r.number, what);
        }
        if (n >= TABLE_MAX_ROWS) {
            snprintf(what, sizeof(what), "more than %d rows (the table format's limit)",
                     TABLE_MAX_ROWS);
            return fail(r.file, message, messageSize, path, r.number, what);
        }
        if (rows) {
            if (n >= capacity) {
                return fail(r.file, message, messageSize, path, r.number,
                            "the file changed while read");
            }
            memcpy(rows + n * TABLE_COLUMNS, row, sizeof(row));
        }
        memcpy(previous, row, sizeof(row));
        n++;
    }
    if (status < 0) {
        return fail(r.file, message, messageSize, path, r.number, what);
    }
    fclose(r.file);
    if (!header) {
        return fail(NULL, message, messageSize, path, 0,
                    "expected the header line '" TABLE_HEADER "'");
    }
    if (n == 0) {
        return fail(NULL, message, messageSize, path, 0, "needs at least 1 data line, found 0");
    }
    if (rows && n != capacity) {
        return fail(NULL, message, messageSize, path, 0, "the file changed while read");
    }
    *count = n;
    return 0;
}

size_t tableRowAtOrBefore(const double rows[], size_t count, double s) {
    size_t low = 0, high = count;   /* the answer + 1 lies in [low, high] */
    while (low < high) {
        size_t middle = low + (high - low) / 2;
        if (rows[middle * TABLE_COLUMNS] <= s + TIME_TOLERANCE) {
            low = middle + 1;
        } else {
            high = middle;
        }
    }
    return low == 0 ? count : low - 1;
}

int tableIsValid(const double rows[], size_t count) {
    char what[WHAT_SIZE];
    if (count < 1 || count > TABLE_MAX_ROWS || !rows) {
        return 0;
    }
    for (size_t i = 0; i < count; i++) {
        const double *row = rows + i * TABLE_COLUMNS;
        if (!isfinite(row[0]) || !checkRow(row, i > 0 ? row - TABLE_COLUMNS : NULL, what)) {
            return 0;
        }
    }
    return 1;
}
