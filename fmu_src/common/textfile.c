#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L   /* stat() */
#endif

#include <locale.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <sys/stat.h>

#include "textfile.h"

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

/* a UTF-8 byte-order mark at the start of the file is skipped */
static void skipByteOrderMark(FILE *file) {
    unsigned char bom[3];
    if (fread(bom, 1, 3, file) != 3 || memcmp(bom, "\xEF\xBB\xBF", 3) != 0) {
        rewind(file);
    }
}

int textOpen(TextFile *f, const char *path, const TextFormat *format, char *message,
             size_t messageSize) {
    char what[TEXT_WHAT_SIZE];
    unsigned long long size = 0;

    f->format = format;
    f->path = path;
    f->file = NULL;
    f->number = 0;
    f->length = 0;
    if (!regularFileSize(path, &size)) {
        return textFail(f, "no such file, or not a regular file (a folder, a FIFO or a device)",
                        message, messageSize);
    }
    if (size > format->maxFileSize) {
        snprintf(what, sizeof(what), "larger than %llu bytes (the %s format's limit)",
                 format->maxFileSize, format->name);
        return textFail(f, what, message, messageSize);
    }
    f->file = fopen(path, "rb");
    if (!f->file) {
        return textFail(f, "cannot open the file", message, messageSize);
    }
    skipByteOrderMark(f->file);
    return 0;
}

/* The next line (split at LF, the CR of a CR LF dropped) into f->text: 1, or 0 at the end of
   the file, -1 with the problem in what. */
static int readLine(TextFile *f, char *what) {
    const size_t limit = f->format->maxLine;
    size_t n = 0;
    int c;
    f->number++;
    while ((c = getc(f->file)) != EOF && c != '\n' && n <= limit) {
        f->text[n++] = (char)c;
    }
    if (c == EOF && ferror(f->file)) {
        snprintf(what, TEXT_WHAT_SIZE, "read error");
        return -1;
    }
    if (c == EOF && n == 0) {
        f->number--;
        return 0;
    }
    if (c == '\n' && n > 0 && f->text[n - 1] == '\r') {
        n--;
    }
    if (n > limit) {
        snprintf(what, TEXT_WHAT_SIZE, "longer than %zu bytes (the %s format's limit)", limit,
                 f->format->name);
        return -1;
    }
    f->text[n] = '\0';
    f->length = n;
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
static int checkText(const TextFile *f, char *what) {
    const unsigned char *s = (const unsigned char *)f->text;
    for (size_t i = 0; i < f->length;) {
        size_t length = utf8Length(s + i, f->length - i);
        if ((s[i] < 0x20 && s[i] != '\t') || s[i] == 0x7F) {
            snprintf(what, TEXT_WHAT_SIZE, "control character 0x%02X (only tab is allowed in a "
                     "line; lines end with LF or CR LF)", s[i]);
            return 0;
        }
        if (length == 0) {
            snprintf(what, TEXT_WHAT_SIZE, "not UTF-8 text (byte %zu of the line)", i + 1);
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

int textNextLine(TextFile *f, char **line, char *what) {
    int status;
    while ((status = readLine(f, what)) == 1) {
        char *s = f->text;
        if (!checkText(f, what)) {
            return -1;
        }
        while (isBlank(*s)) {
            s++;
        }
        if (*s != '\0' && *s != '#') {
            *line = s;
            return 1;
        }
    }
    if (status == 0) {
        fclose(f->file);
        f->file = NULL;
    }
    return status;
}

int textFail(TextFile *f, const char *what, char *message, size_t messageSize) {
    if (f->file) {
        snprintf(message, messageSize, "%s, line %zu: %s", f->path, f->number, what);
        fclose(f->file);
        f->file = NULL;
    } else {
        snprintf(message, messageSize, "%s: %s", f->path, what);
    }
    return 1;
}

int textIsHeader(const char *line, const char *header) {
    for (; *line; line++) {
        if (!isBlank(*line) && *line != *header++) {
            return 0;
        }
    }
    return *header == '\0';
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

int textParseNumber(char *field, double *value) {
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

void textQuote(char *line, char excerpt[TEXT_EXCERPT_SIZE]) {
    const char *s = trim(line);
    size_t n = 0;
    while (s[n] && n < TEXT_QUOTED) {
        excerpt[n] = s[n] >= ' ' && s[n] <= '~' ? s[n] : '?';
        n++;
    }
    snprintf(excerpt + n, TEXT_EXCERPT_SIZE - n, "%s", s[n] ? "..." : "");
}
