#include <stdio.h>
#include <string.h>

#include "cosimulation.h"
#include "table.h"
#include "tablefile.h"

Status loadTable(ModelInstance *comp, const char *file, const char *resourceName,
                 const char *parameter, double **rows, size_t *count) {
    char *path = NULL;
    char message[1024];
    size_t n = 0;

    *rows = NULL;
    if (!file || !*file) {
        size_t length;
        if (!resourceName) {
            logError(comp, "%s is empty: name the table file to read.", parameter);
            return Error;
        }
        if (!comp->resourcePath) {
            logError(comp, "%s is empty and the importer gave no resource location.", parameter);
            return Error;
        }
        length = strlen(comp->resourcePath) + strlen(resourceName) + 1;
        path = allocateMemory(comp, length, 1);
        if (!path) {
            logError(comp, "Out of memory.");
            return Error;
        }
        snprintf(path, length, "%s%s", comp->resourcePath, resourceName);
        file = path;
    }
    /* twice: count and check, then store (the file's size alone does not give the rows) */
    if (tableRead(file, NULL, 0, &n, message, sizeof(message)) == 0) {
        *rows = allocateMemory(comp, n * TABLE_COLUMNS, sizeof(double));
        if (!*rows) {
            snprintf(message, sizeof(message), "out of memory");
        } else if (tableRead(file, *rows, n, &n, message, sizeof(message)) != 0) {
            freeMemory(comp, *rows);
            *rows = NULL;
        }
    }
    freeMemory(comp, path);
    if (!*rows) {
        logError(comp, "Cannot load the %s table: %s.", parameter, message);
        return Error;
    }
    *count = n;
    return OK;
}
