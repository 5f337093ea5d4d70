#ifndef TEXTFILE_H
#define TEXTFILE_H

/* The text rules shared by the FMUs' numeric CSV readers (lut.c's LUT, table.c's time tables;
   their Python twins check the same): a regular file within the format's size limit, an
   optional UTF-8 byte-order mark, lines split at LF (the CR of a CR LF dropped) within the
   format's line limit, UTF-8 without control characters but tab, blank and '#' lines skipped,
   and decimal numbers that C and Python read alike. Each reader adds its own header, columns
   and checks. */

#include <stddef.h>
#include <stdio.h>

#define TEXT_MAX_LINE 4096           /* the largest line limit a format may have */
#define TEXT_WHAT_SIZE 200           /* room for the problem of one line */
#define TEXT_QUOTED 60               /* bytes of a bad line quoted in its message */
#define TEXT_EXCERPT_SIZE (TEXT_QUOTED + 4)

typedef struct {
    const char *name;                /* "LUT", "table": names the limits in messages */
    size_t maxLine;                  /* bytes of a line without its end, <= TEXT_MAX_LINE */
    unsigned long long maxFileSize;  /* bytes */
} TextFormat;

typedef struct {
    const TextFormat *format;
    const char *path;
    FILE *file;                      /* NULL once closed */
    size_t number;                   /* of the line read last, from 1 */
    size_t length;                   /* of text, in bytes */
    char text[TEXT_MAX_LINE + 2];    /* the line without its end (room for a CR), NUL-ended */
} TextFile;

/* Opens path: 0, else 1 with "<path>: <problem>" in message. */
int textOpen(TextFile *f, const char *path, const TextFormat *format, char *message,
             size_t messageSize);

/* The next line that is neither blank nor a comment, its leading blanks skipped, in *line: 1;
   0 at the end of the file (then closed); -1 with the problem (TEXT_WHAT_SIZE) in what. */
int textNextLine(TextFile *f, char **line, char *what);

/* "<path>, line <n>: <what>" while the file is open, else "<path>: <what>", into message;
   closes the file and returns 1 (a reader's failure). */
int textFail(TextFile *f, const char *what, char *message, size_t messageSize);

/* whether line, its blanks removed, is header */
int textIsHeader(const char *line, const char *header);

/* a field (blanks around it allowed) -> a finite decimal number, '.' the decimal separator
   whatever the host's locale; 0 if it is none. The field may be changed. */
int textParseNumber(char *field, double *value);

/* line with its trailing blanks cut, its start quoted for a message (printable ASCII, the rest
   as '?', "..." if cut short) */
void textQuote(char *line, char excerpt[TEXT_EXCERPT_SIZE]);

#endif /* TEXTFILE_H */
