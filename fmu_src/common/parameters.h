#ifndef PARAMETERS_H
#define PARAMETERS_H

/* The getters and setters the models share for their String, Enumeration and Boolean
   variables (called from each model's getString, setInt64, getBoolean, ...). vr is the value
   reference asked for, expected the variable's; another vr is an unknown one. Setting a
   parameter makes the model configure again (every ModelData has isConfigured). */

#include "model.h"

Status getStringParameter(ModelInstance *comp, ValueReference vr, ValueReference expected,
                          const char *value, const char *values[], size_t nValues,
                          size_t *index);

/* *value becomes a copy of values[*index] (NULL: "") */
Status setStringParameter(ModelInstance *comp, ValueReference vr, ValueReference expected,
                          const char *name, char **value, const char *const values[],
                          size_t nValues, size_t *index);

/* whether name may be set now and value is in low..high; an Error "<name> must be <choices>,
   got <value>." if it is not */
bool enumValueAllowed(ModelInstance *comp, const char *name, int64_t value, int64_t low,
                      int64_t high, const char *choices);

/* FMI 2 has an Integer where FMI 3 has a UInt64 (the sizes M and N, a seed): false, with the
   message of this FMU's version logged as an Error, if such a variable (isUInt64) is accessed
   as the other type */
bool uint64OfThisType(ModelInstance *comp, bool isUInt64, bool asInt64, const char *inFmi2,
                      const char *inFmi3);

/* whether the size parameter name may be set to value now: in 1..max and, in FMI 2 (one
   variable per element), equal to fixed; an Error saying why not */
bool sizeValueAllowed(ModelInstance *comp, const char *name, uint64_t value, int fixed,
                      int max);

/* after a parameter was set: configure again */
void parameterChanged(ModelInstance *comp);

/* the Boolean output at *value, evaluated first */
Status getBooleanOutput(ModelInstance *comp, ValueReference vr, ValueReference expected,
                        const bool *value, bool values[], size_t nValues, size_t *index);

/* an output: an Error whatever is set */
Status setBooleanOutput(ModelInstance *comp, ValueReference vr, ValueReference expected,
                        const char *name, size_t nValues, size_t *index);

#endif /* PARAMETERS_H */
