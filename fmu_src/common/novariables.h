#ifndef NOVARIABLES_H
#define NOVARIABLES_H

/* The getter and setter (model.h) of a variable type a model has none of: every value
   reference is unknown. A model's variables.c expands one line per such type, e.g.
   NO_VARIABLES(Boolean, bool, const bool, "Boolean") (no semicolon after it). */

#include "float64.h"

#define NO_VARIABLES(TYPE, GET_TYPE, SET_TYPE, NAME) \
    Status get##TYPE(ModelInstance *comp, ValueReference vr, GET_TYPE values[], size_t nValues, \
                     size_t *index) { \
        (void)values, (void)nValues, (void)index; \
        return unknownReference(comp, "Get " NAME, vr); \
    } \
    Status set##TYPE(ModelInstance *comp, ValueReference vr, SET_TYPE values[], size_t nValues, \
                     size_t *index) { \
        (void)values, (void)nValues, (void)index; \
        return unknownReference(comp, "Set " NAME, vr); \
    }

#endif /* NOVARIABLES_H */
