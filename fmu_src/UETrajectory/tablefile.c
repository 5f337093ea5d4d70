#include <stdio.h>
#include <string.h>

#include "datafile.h"
#include "table.h"
#include "tablefile.h"

/* a bare file name (no folder) is a file of the resources folder: a master that runs several
   instances of one FMU from one unpacked copy (libcosim, per GUID) gives each its own table */
Status loadTable(ModelInstance *comp, const char *file, const char *resourceName,
                 const char *parameter, double **rows, size_t *count) {
    char what[80];
    const bool bare = file && *file && !strpbrk(file, "/\\");
    const DataFile table = {parameter, bare ? file : resourceName, what, tableRead,
                            TABLE_COLUMNS};
    snprintf(what, sizeof(what), "%s table", parameter);
    return loadDataFile(comp, &table, bare ? NULL : file, 0, rows, count);
}
