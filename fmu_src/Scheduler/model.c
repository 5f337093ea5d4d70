#include <string.h>

#include "cosimulation.h"
#include "model.h"
#include "schedule.h"

void setStartValues(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    memset(d, 0, sizeof(*d));
    d->K = 1;
    d->slot = SCHEDULER_DEFAULT_SLOT;
    d->ue = 1;
}

/* the setters check K and slot; nothing to load */
Status configure(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    d->t0 = comp->time;
    d->isConfigured = true;
    comp->isDirtyValues = true;
    logEvent(comp, "K = %lld UEs, slot %g s, lag %g s, lead %g s.", (long long)d->K, d->slot,
             d->lag, d->lead);
    return OK;
}

Status startRun(ModelInstance *comp) {
    return configure(comp);
}

/* the inputs hold the UEs' positions at t - lag (a master's connection delay), so the UE
   served then is chosen (before the start time: at it); a lead names the UE served that much
   later, as the BS announces it to the controller (t + lead as one double sum, as its own) */
Status calculateValues(ModelInstance *comp) {
    ModelData *d = &comp->modelData;
    double s = comp->time - d->lag;
    int64_t served;

    if (!d->isConfigured) {
        configure(comp);
    }
    if (!(s >= d->t0)) {
        s = d->t0;
    }
    served = slotUe(s, (uint64_t)d->K, d->slot);
    memcpy(d->p, d->inputs[served - 1], sizeof(d->p));
    d->ue = slotUe(s + d->lead, (uint64_t)d->K, d->slot);     /* s + 0 is s */
    return OK;
}
