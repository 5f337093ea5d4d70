#include <string.h>

#include "cosimulation.h"
#include "statebytes.h"

double *copyDoubles(const ModelInstance *comp, const double *src, size_t n) {
    double *copy = allocateMemory(comp, n, sizeof(double));
    if (copy) {
        memcpy(copy, src, n * sizeof(double));
    }
    return copy;
}

bool copyString(const ModelInstance *comp, char **copy, const char *src) {
    *copy = src ? duplicateString(comp, src) : NULL;
    return !src || *copy;
}

void writeString(ByteStream *stream, const char *s) {
    uint64_t length = s ? strlen(s) : 0;
    writeBytes(stream, &length, sizeof(length));
    writeBytes(stream, s, (size_t)length);
}

char *readString(const ModelInstance *comp, ByteStream *stream) {
    uint64_t length;
    char *s;
    if (!readBytes(stream, &length, sizeof(length)) || length > stream->size - stream->position
        || !(s = allocateMemory(comp, (size_t)length + 1, 1))) {
        return NULL;
    }
    if (!readBytes(stream, s, (size_t)length)) {
        freeMemory(comp, s);
        return NULL;
    }
    s[length] = '\0';
    return s;
}

bool readDoubles(const ModelInstance *comp, ByteStream *stream, double **out, size_t n) {
    if (n > (stream->size - stream->position) / sizeof(double)) {
        return false;
    }
    *out = allocateMemory(comp, n, sizeof(double));
    return *out && readBytes(stream, *out, n * sizeof(double));
}
