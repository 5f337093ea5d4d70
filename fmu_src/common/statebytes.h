#ifndef STATEBYTES_H
#define STATEBYTES_H

/* The deep copies and (de)serialization of ModelData's own memory that every model does for
   the FMU state functions: arrays of doubles and file-name strings. */

#include "model.h"

/* a copy of the n doubles at src in new memory; NULL if out of memory */
double *copyDoubles(const ModelInstance *comp, const double *src, size_t n);

/* *copy = a copy of src in new memory (NULL for NULL); false if out of memory */
bool copyString(const ModelInstance *comp, char **copy, const char *src);

/* s as its length (uint64_t) and its bytes; NULL as "" */
void writeString(ByteStream *stream, const char *s);

/* a string writeString wrote, NUL-ended in new memory; NULL if the stream is corrupt or
   memory is out */
char *readString(const ModelInstance *comp, ByteStream *stream);

/* n doubles of the stream into new memory (*out; left allocated if the stream then fails);
   false if the stream cannot hold them or memory is out */
bool readDoubles(const ModelInstance *comp, ByteStream *stream, double **out, size_t n);

#endif /* STATEBYTES_H */
