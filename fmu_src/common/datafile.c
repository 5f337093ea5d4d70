#include <stdio.h>
#include <string.h>

#include "cosimulation.h"
#include "datafile.h"

/* the resource's path in new memory, NULL (logged) if there is none */
static char *resourceFile(ModelInstance *comp, const DataFile *data) {
    size_t length;
    char *path;
    if (!comp->resourcePath) {
        logError(comp, "%s is empty and the importer gave no resource location.",
                 data->parameter);
        return NULL;
    }
    length = strlen(comp->resourcePath) + strlen(data->resourceName) + 1;
    path = allocateMemory(comp, length, 1);
    if (!path) {
        logError(comp, "Out of memory.");
        return NULL;
    }
    snprintf(path, length, "%s%s", comp->resourcePath, data->resourceName);
    return path;
}

Status loadDataFile(ModelInstance *comp, const DataFile *data, const char *file, size_t before,
                    double **buffer, size_t *count) {
    char *path = NULL;
    char message[1024];
    size_t n = 0;

    *buffer = NULL;
    if (!file || !*file) {
        if (!(path = resourceFile(comp, data))) {
            return Error;
        }
        file = path;
    }
    if (data->read(file, NULL, 0, &n, message, sizeof(message)) == 0) {
        *buffer = allocateMemory(comp, before + data->doublesPerItem * n, sizeof(double));
        if (!*buffer) {
            snprintf(message, sizeof(message), "out of memory");
        } else if (data->read(file, *buffer + before, n, &n, message, sizeof(message)) != 0) {
            freeMemory(comp, *buffer);
            *buffer = NULL;
        }
    }
    freeMemory(comp, path);
    if (!*buffer) {
        logError(comp, "Cannot load the %s: %s.", data->what, message);
        return Error;
    }
    *count = n;
    return OK;
}
