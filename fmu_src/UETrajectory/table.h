#ifndef TABLE_H
#define TABLE_H

/* Time tables t,x,y,z: the UETrajectory's trajectory and the Localizer's replayed fixes
   (docs/plant-fmus.md, "The table format"). plant/tables.py's read_table is the Python twin:
   the same limits, the same lines accepted, the same first problem reported. */

#include <stddef.h>

#define TABLE_HEADER "t,x,y,z"
#define TABLE_COLUMNS 4                 /* doubles per row: t, x, y, z */
#define TABLE_MAX_LINE 4096             /* bytes of a line, without its LF or CR LF */
#define TABLE_MAX_FILE_SIZE 67108864    /* bytes (64 MiB) */
#define TABLE_MAX_ROWS 4194304          /* 2^22 rows (128 MiB of doubles) */
#define TIME_TOLERANCE 1e-9             /* s: a time this close to a row's time is that row's */

/* Reads the table at path. With rows == NULL it checks the whole file and counts its rows
   (into *count); otherwise it stores up to capacity rows of TABLE_COLUMNS doubles. Returns 0
   on success, else 1 with "<path>, line <n>: <problem>" (or "<path>: <problem>") in message. */
int tableRead(const char *path, double rows[], size_t capacity, size_t *count, char *message,
              size_t messageSize);

/* whether rows holds what tableRead accepts (for FMU states read back from bytes) */
int tableIsValid(const double rows[], size_t count);

/* the index of the last row with time <= s + TIME_TOLERANCE, or count if there is none */
size_t tableRowAtOrBefore(const double rows[], size_t count, double s);

#endif /* TABLE_H */
