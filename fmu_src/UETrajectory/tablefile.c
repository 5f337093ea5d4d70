#include <stdio.h>

#include "datafile.h"
#include "table.h"
#include "tablefile.h"

Status loadTable(ModelInstance *comp, const char *file, const char *resourceName,
                 const char *parameter, double **rows, size_t *count) {
    char what[80];
    const DataFile table = {parameter, resourceName, what, tableRead, TABLE_COLUMNS};
    snprintf(what, sizeof(what), "%s table", parameter);
    return loadDataFile(comp, &table, file, 0, rows, count);
}
