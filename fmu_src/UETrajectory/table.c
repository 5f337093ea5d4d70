#include <math.h>
#include <stdio.h>
#include <string.h>

#include "constants.h"
#include "table.h"
#include "textfile.h"

static const char *const COLUMN_NAMES[TABLE_COLUMNS] = {"t", "x", "y", "z"};
static const TextFormat TABLE_FORMAT = {"table", TABLE_MAX_LINE, TABLE_MAX_FILE_SIZE};
typedef char tableLinesFitTextFile[TABLE_MAX_LINE <= TEXT_MAX_LINE ? 1 : -1];

/* a data line -> its TABLE_COLUMNS numbers; 0 with the problem in what */
static int parseRow(char *s, double row[], char *what) {
    char excerpt[TEXT_EXCERPT_SIZE];
    char *field = s;
    textQuote(s, excerpt);
    for (int i = 0; i < TABLE_COLUMNS; i++) {
        char *comma = strchr(field, ',');
        if ((i < TABLE_COLUMNS - 1) != (comma != NULL)) {
            break;
        }
        if (comma) {
            *comma = '\0';
        }
        if (!textParseNumber(field, &row[i])) {
            break;
        }
        if (i == TABLE_COLUMNS - 1) {
            return 1;
        }
        field = comma + 1;
    }
    snprintf(what, TEXT_WHAT_SIZE, "expected %d finite numbers '" TABLE_HEADER "', got '%s'",
             TABLE_COLUMNS, excerpt);
    return 0;
}

/* a parsed row against the one before it (previous == NULL for the first); 0 with the
   problem in what */
static int checkRow(const double row[], const double *previous, char *what) {
    if (previous && !(row[0] > previous[0])) {
        snprintf(what, TEXT_WHAT_SIZE, "time %.17g s is not after the previous row's %.17g s "
                 "(times must increase strictly)", row[0], previous[0]);
        return 0;
    }
    for (int i = 1; i < TABLE_COLUMNS; i++) {
        if (!(fabs(row[i]) <= MAX_COORDINATE)) {
            snprintf(what, TEXT_WHAT_SIZE, "%s = %.17g m is beyond +/- %g m", COLUMN_NAMES[i],
                     row[i], MAX_COORDINATE);
            return 0;
        }
    }
    return 1;
}

int tableRead(const char *path, double rows[], size_t capacity, size_t *count, char *message,
              size_t messageSize) {
    TextFile f;
    char what[TEXT_WHAT_SIZE], *s;
    double row[TABLE_COLUMNS], previous[TABLE_COLUMNS] = {0.0, 0.0, 0.0, 0.0};
    size_t n = 0;
    int header = 0, status;

    if (textOpen(&f, path, &TABLE_FORMAT, message, messageSize) != 0) {
        return 1;
    }
    while ((status = textNextLine(&f, &s, what)) == 1) {
        if (!header) {
            if (!textIsHeader(s, TABLE_HEADER)) {
                return textFail(&f, "expected the header line '" TABLE_HEADER "'", message,
                                messageSize);
            }
            header = 1;
            continue;
        }
        if (!parseRow(s, row, what) || !checkRow(row, n > 0 ? previous : NULL, what)) {
            return textFail(&f, what, message, messageSize);
        }
        if (n >= TABLE_MAX_ROWS) {
            snprintf(what, sizeof(what), "more than %d rows (the table format's limit)",
                     TABLE_MAX_ROWS);
            return textFail(&f, what, message, messageSize);
        }
        if (rows) {
            if (n >= capacity) {
                return textFail(&f, "the file changed while read", message, messageSize);
            }
            memcpy(rows + n * TABLE_COLUMNS, row, sizeof(row));
        }
        memcpy(previous, row, sizeof(row));
        n++;
    }
    if (status < 0) {
        return textFail(&f, what, message, messageSize);
    }
    if (!header) {
        return textFail(&f, "expected the header line '" TABLE_HEADER "'", message, messageSize);
    }
    if (n == 0) {
        return textFail(&f, "needs at least 1 data line, found 0", message, messageSize);
    }
    if (rows && n != capacity) {
        return textFail(&f, "the file changed while read", message, messageSize);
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
    char what[TEXT_WHAT_SIZE];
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
