#ifndef TABLEFILE_H
#define TABLEFILE_H

/* Loading a time table (table.h) into an FMU instance, with the instance's memory functions. */

#include "model.h"

/* Reads file (NULL or empty: resourceName in the FMU's resources folder; a bare name without a
   folder: that file of the resources folder) into *rows
   (allocated, TABLE_COLUMNS doubles per row) and *count. An Error naming the parameter and the
   reader's message if it cannot. */
Status loadTable(ModelInstance *comp, const char *file, const char *resourceName,
                 const char *parameter, double **rows, size_t *count);

#endif /* TABLEFILE_H */
