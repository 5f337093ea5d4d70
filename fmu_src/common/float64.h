#ifndef FLOAT64_H
#define FLOAT64_H

/* Float64 variables of any model: where they live in the instance, who may set them and which
   values they take. The getters and setters of model.h for Float64 are in common/float64.c;
   each model describes its variables with the three functions below (in its variables.c). */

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

/* in lookupFloat64's switch: a case's variable, found (*var filled, return true) */
#define FLOAT64_VARIABLE(DATA, LENGTH, KIND, RANGE, NAME) \
    *var = (Float64Variable){DATA, LENGTH, KIND, RANGE, NAME}; \
    return true

/* implemented by the model: the whole variable whose (first) value reference is vr */
bool lookupFloat64(ModelInstance *comp, ValueReference vr, Float64Variable *var);
/* implemented by the model: the first value reference of every Float64 variable, ascending
   (FMI 2 addresses array elements as base + offset) */
const ValueReference *float64References(size_t *count);
/* implemented by the model: its bookkeeping after var was set (e.g. a parameter -> reconfigure) */
void float64WasSet(ModelInstance *comp, const Float64Variable *var);

/* FMI 3: vr names a whole variable; FMI 2: vr names one element of an array */
bool findFloat64(ModelInstance *comp, ValueReference vr, Float64Variable *var);
/* an error for nValues too small for one more value */
bool hasRoom(ModelInstance *comp, size_t nValues, size_t index);
/* logs "<function>: unknown value reference <vr>." and returns Error */
Status unknownReference(ModelInstance *comp, const char *function, ValueReference vr);

#endif /* FLOAT64_H */
