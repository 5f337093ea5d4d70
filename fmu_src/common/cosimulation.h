#ifndef COSIMULATION_H
#define COSIMULATION_H

/* Version-independent part of the FMI API: instance life cycle, logging, state checks,
   stepping and FMU states. fmi2Functions.c and fmi3Functions.c only translate to it. */

#include <stdarg.h>

#include "model.h"

ModelInstance *createModelInstance(const ModelInstance *prototype,
                                   const char *instantiationToken, const char *resourcePath);
void freeModelInstance(ModelInstance *comp);
bool isInstance(const ModelInstance *comp);
Status resetModelInstance(ModelInstance *comp);

void logMessage(const ModelInstance *comp, Status status, LogCategory category,
                const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

#define logError(comp, ...) logMessage(comp, Error, LogStatusError, __VA_ARGS__)
#define logWarning(comp, ...) logMessage(comp, Warning, LogStatusWarning, __VA_ARGS__)
#define logEvent(comp, ...) logMessage(comp, OK, LogEvents, __VA_ARGS__)
#define logCall(comp, ...) logMessage(comp, OK, LogCalls, __VA_ARGS__)

Status setDebugLogging(ModelInstance *comp, bool loggingOn, size_t nCategories,
                       const char *const categories[]);

const char *stateName(ModelState state);
bool allowedState(ModelInstance *comp, unsigned int states, const char *function);
bool allowedToSet(ModelInstance *comp, VariableKind kind, const char *name);

void *allocateMemory(const ModelInstance *comp, size_t nobj, size_t size);
void freeMemory(const ModelInstance *comp, void *obj);
char *duplicateString(const ModelInstance *comp, const char *string);

Status evaluate(ModelInstance *comp);
Status enterConfigurationMode(ModelInstance *comp);
Status exitConfigurationMode(ModelInstance *comp);
Status enterInitializationMode(ModelInstance *comp, double startTime);
Status exitInitializationMode(ModelInstance *comp);
Status terminate(ModelInstance *comp);
Status doStep(ModelInstance *comp, double currentCommunicationPoint,
              double communicationStepSize);

Status getFMUState(ModelInstance *comp, void **state);
Status setFMUState(ModelInstance *comp, const void *state);
Status freeFMUState(ModelInstance *comp, void **state);
Status serializedFMUStateSize(ModelInstance *comp, const void *state, size_t *size);
Status serializeFMUState(ModelInstance *comp, const void *state, unsigned char buffer[],
                         size_t size);
Status deserializeFMUState(ModelInstance *comp, const unsigned char buffer[], size_t size,
                           void **state);

#endif /* COSIMULATION_H */
