#include <math.h>
#include <string.h>

#include "cosimulation.h"
#include "model.h"
#include "table.h"
#include "tablefile.h"

void setStartValues(ModelInstance *comp) {
    memset(&comp->modelData, 0, sizeof(comp->modelData));
    comp->modelData.lead = DEFAULT_LEAD;
}

Status configure(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    double *rows;
    size_t count;

    if (loadTable(comp, d->trajectory_file, TRAJECTORY_FILE_NAME, "trajectory_file", &rows,
                  &count) != OK) {
        return Error;
    }
    freeMemory(comp, d->rows);
    d->rows = rows;
    d->rowCount = count;
    d->warnedBefore = d->warnedAfter = false;
    d->isConfigured = true;
    comp->isDirtyValues = true;
    logEvent(comp, "Loaded %zu rows from %.17g s to %.17g s from %s.", count, rows[0],
             rows[(count - 1) * TABLE_COLUMNS],
             d->trajectory_file && *d->trajectory_file ? d->trajectory_file
                                                       : "resources/" TRAJECTORY_FILE_NAME);
    return OK;
}

Status startRun(ModelInstance *comp) {
    Status status = comp->modelData.isConfigured ? OK : configure(comp);
    comp->modelData.warnedBefore = comp->modelData.warnedAfter = false;
    comp->isDirtyValues = true;
    return status;
}

static void copyRow(const ModelData *d, size_t i, double p[3]) {
    memcpy(p, d->rows + i * TABLE_COLUMNS + 1, 3 * sizeof(double));
}

/* p at table time s: a row within TIME_TOLERANCE exactly, else linear between its two
   neighbours; before the first / after the last row that row (a Warning, once) */
static Status positionAt(ModelInstance *comp, double s) {
    ModelData *d = &comp->modelData;
    const size_t last = d->rowCount - 1;
    const size_t i = tableRowAtOrBefore(d->rows, d->rowCount, s);
    const double *a, *b;
    bool before, *warned;
    double w;

    if (i < last) {
        a = d->rows + i * TABLE_COLUMNS;
        if (s >= a[0] - TIME_TOLERANCE && s <= a[0] + TIME_TOLERANCE) {
            copyRow(d, i, d->p);
            return OK;
        }
        b = a + TABLE_COLUMNS;
        w = (s - a[0]) / (b[0] - a[0]);
        for (int j = 1; j <= 3; j++) {
            d->p[j - 1] = a[j] + w * (b[j] - a[j]);
        }
        return OK;
    }
    before = i == d->rowCount;
    copyRow(d, before ? 0 : last, d->p);
    warned = before ? &d->warnedBefore : &d->warnedAfter;
    if ((!before && s <= d->rows[last * TABLE_COLUMNS] + TIME_TOLERANCE) || *warned) {
        return OK;
    }
    *warned = true;
    logWarning(comp, "t = %.17g s: t + lead = %.17g s is %s the trajectory table (%.17g s); the "
               "output holds its %s row.", comp->time, s,
               before ? "before the start of" : "after the end of",
               d->rows[(before ? 0 : last) * TABLE_COLUMNS], before ? "first" : "last");
    return Warning;
}

Status calculateValues(ModelInstance *comp) {
    double s;
    if (!comp->modelData.isConfigured) {
        Status status = configure(comp);
        if (status > Warning) {
            return status;
        }
    }
    s = comp->time + comp->modelData.lead;
    if (!isfinite(s)) {
        logError(comp, "t + lead = %g s is not finite.", s);
        return Error;
    }
    return positionAt(comp, s);
}
