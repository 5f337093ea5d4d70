#ifndef VARIABLES_H
#define VARIABLES_H

/* Where the Float64 variables live in the instance, who may set them and which values they
   take; the getters and setters of model.h are in variables.c. */

#include "model.h"

typedef enum {
    RangeAny,          /* finite */
    RangeNonNegative,  /* finite and >= 0 */
    RangePositive,     /* finite and > 0 */
    RangeUnit,         /* in [0, 1] */
    RangeOpenUnit      /* in (0, 1) */
} ValueRange;

typedef struct {
    double *data;
    size_t length;
    VariableKind kind;
    ValueRange range;  /* checked when set, except for inputs */
    const char *name;
} Float64Variable;

bool findFloat64(ModelInstance *comp, ValueReference vr, Float64Variable *var);

#endif /* VARIABLES_H */
