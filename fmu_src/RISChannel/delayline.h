#ifndef DELAYLINE_H
#define DELAYLINE_H

/* The control delay line (docs/physics.md section 6), keyed by time: records (t, r_hat, V) in
   time order in a ring buffer that grows as needed. The setting in effect at t is the newest
   record with time <= t - t_d + DELAY_TOLERANCE, or the oldest one while there is none (the
   first setting is held until the first delayed one arrives). */

#include <stdbool.h>
#include <stddef.h>

struct ModelInstance;

typedef struct {
    size_t width;      /* doubles per record: t, r_hat[3], V[cells] */
    size_t capacity;   /* records the buffer holds */
    size_t head;       /* index of the oldest record */
    size_t count;
    double *records;
} DelayLine;

#define RECORD_TIME 0
#define RECORD_R_HAT 1
#define RECORD_V 4

void delayInit(DelayLine *line, size_t cells);
void delayFree(const struct ModelInstance *comp, DelayLine *line);
/* the record i (0: the oldest) */
const double *delayRecord(const DelayLine *line, size_t i);
/* records (t, r_hat, V); a record at the same instant is overwritten. false: out of memory */
bool delayPush(const struct ModelInstance *comp, DelayLine *line, double t, const double rHat[3],
               const double V[]);
/* the record in effect at t (NULL while empty); the older ones are dropped */
const double *delayInEffect(DelayLine *line, double t, double delay);
/* a deep copy with capacity = count; false: out of memory */
bool delayCopy(const struct ModelInstance *comp, DelayLine *dst, const DelayLine *src);

#endif /* DELAYLINE_H */
