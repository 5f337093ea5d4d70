#ifndef CONFIG_H
#define CONFIG_H

/* Scheduler: the BS's round-robin TDMA schedule; passes on the true position of the UE it
   serves, chosen from the K UEs' positions, or names the UE it will serve after a lead
   (docs/plant-fmus.md). */

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define MODEL_IDENTIFIER Scheduler
#define INSTANTIATION_TOKEN "{35da03a6-dea3-4632-a223-bc3adccc1226}"

#define SCHEDULER_MAX_UES 4          /* the inputs p1 .. p4 (the FMI 2 controller's UEs) */
#define SCHEDULER_DEFAULT_SLOT 0.01  /* s, the controller's default */

typedef unsigned int ValueReference;

/* FMI 3 addresses an array by its first value reference; FMI 2 uses one per element */
enum {
    vr_time = 0,
    vr_K = 1,
    vr_slot = 2,
    vr_lag = 3,
    vr_p1 = 4,          /* p1 .. p4: 3 references each */
    vr_p = 16,
    vr_ue = 19,
    vr_lead = 20
};

typedef struct {
    int64_t K;
    double slot, lag, lead;
    double inputs[SCHEDULER_MAX_UES][3];
    double p[3];
    int64_t ue;
    double t0;          /* the run's start time: the schedule's times are not before it */
    bool isConfigured;
} ModelData;

#endif /* CONFIG_H */
