#ifndef DATAFILE_H
#define DATAFILE_H

/* Loading the data file a String parameter names (a LUT, a time table) into an FMU instance's
   memory, through the importer's memory functions. */

#include "model.h"

/* A reader of one file format (lutRead, tableRead): with values == NULL it checks the whole
   file and counts its items into *count; otherwise it stores capacity items. 0 on success,
   else 1 with the problem (naming the file) in message. */
typedef int DataFileReader(const char *path, double values[], size_t capacity, size_t *count,
                           char *message, size_t messageSize);

typedef struct {
    const char *parameter;     /* the String parameter that names the file */
    const char *resourceName;  /* the file in the FMU's resources folder if it is empty */
    const char *what;          /* the data, for "Cannot load the <what>: ..." */
    DataFileReader *read;
    size_t doublesPerItem;     /* allocated per item (the reader stores at most this many) */
} DataFile;

/* Reads file (NULL or empty: the resource) twice, to count and check and then to store (the
   file's size alone does not give the items), into a new *buffer of before + doublesPerItem
   * count doubles, the items from *buffer + before. An Error naming the problem if it cannot
   (*buffer NULL). */
Status loadDataFile(ModelInstance *comp, const DataFile *data, const char *file, size_t before,
                    double **buffer, size_t *count);

#endif /* DATAFILE_H */
