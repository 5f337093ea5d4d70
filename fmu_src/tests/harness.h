#ifndef HARNESS_H
#define HARNESS_H

/* Shared by the fmpy-free test harness (harness.c), its bad-input and random-call checks
   (badinputs.c) and the replay of the shared test vectors (vectors.c). */

#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "config.h"
#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"
#include "symbol.h"

#define GUID INSTANTIATION_TOKEN
#define HARNESS_CELLS 900     /* FMI2_M * FMI2_N */
#define T_STEP 1e-3

typedef struct {
    unsigned int vr;
    double value;
} RealParameter;

typedef struct {
    int version;
    void *library;
    Function *set, *get, *doStep;  /* cached for the step loop */
    void *instance;
    size_t cells;
    size_t K;              /* > 0: instantiate with K UEs and switch_ahead (else the defaults) */
    int switchAhead;
    unsigned int outVr[4 + HARNESS_CELLS];
    size_t nOutVr;
} Harness;

extern int failures;
extern int quiet;
extern long allocations;   /* FMI 2: blocks the FMU holds through the memory callbacks */

#define CHECK(condition, ...) \
    do { \
        if (!(condition)) { \
            fprintf(stderr, "FAILED (%s:%d): ", __FILE__, __LINE__); \
            fprintf(stderr, __VA_ARGS__); \
            fprintf(stderr, "\n"); \
            failures++; \
        } \
    } while (0)

#define F2(NAME) ((NAME##TYPE *)symbol(h, #NAME))
#define F3(NAME) ((NAME##TYPE *)symbol(h, #NAME))

void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
             fmi2String category, fmi2String message, ...);
void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
             fmi3String message);
Function *symbol(const Harness *h, const char *name);
int instantiate(Harness *h, const char *dir, const char *name, int mode, const char *lutFile,
                size_t M, size_t N);
int instantiateWith(Harness *h, const char *dir, const char *name, int mode, const char *lutFile,
                    size_t M, size_t N, const RealParameter reals[], size_t nReals);
void freeInstance(Harness *h);
void truePosition(double t, double p[3]);
int step(Harness *h, long k, double out[]);

void badInputs(Harness *h, const char *dir);
void randomCalls(Harness *h, const char *dir, long calls, unsigned long seed);
void checkVectors(Harness *h, const char *dir);
void misuse(Harness *h, const char *dir);

#endif /* HARNESS_H */
