#include <string.h>

#include "constants.h"
#include "cosimulation.h"
#include "delayline.h"

void delayInit(DelayLine *line, size_t cells) {
    memset(line, 0, sizeof(*line));
    line->width = RECORD_V + cells;
}

void delayFree(const ModelInstance *comp, DelayLine *line) {
    freeMemory(comp, line->records);
    line->records = NULL;
    line->capacity = line->head = line->count = 0;
}

static double *recordAt(const DelayLine *line, size_t i) {
    return line->records + ((line->head + i) % line->capacity) * line->width;
}

const double *delayRecord(const DelayLine *line, size_t i) {
    return recordAt(line, i);
}

/* the records, oldest first, into a new buffer of capacity records */
static bool relocate(const ModelInstance *comp, DelayLine *line, size_t capacity) {
    double *records = allocateMemory(comp, capacity * line->width, sizeof(double));
    if (!records) {
        return false;
    }
    for (size_t i = 0; i < line->count; i++) {
        memcpy(records + i * line->width, recordAt(line, i), line->width * sizeof(double));
    }
    freeMemory(comp, line->records);
    line->records = records;
    line->capacity = capacity;
    line->head = 0;
    return true;
}

bool delayPush(const ModelInstance *comp, DelayLine *line, double t, const double rHat[3],
               const double V[]) {
    double *record;
    /* time does not go back in a run; if it does, the records after t are dropped */
    while (line->count > 0 && recordAt(line, line->count - 1)[RECORD_TIME] > t + DELAY_TOLERANCE) {
        line->count--;
    }
    if (line->count > 0 && recordAt(line, line->count - 1)[RECORD_TIME] >= t - DELAY_TOLERANCE) {
        record = recordAt(line, line->count - 1);          /* the latest inputs of t win */
    } else {
        if (line->count == line->capacity
            && !relocate(comp, line, line->capacity ? 2 * line->capacity : 4)) {
            return false;
        }
        line->count++;
        record = recordAt(line, line->count - 1);
    }
    record[RECORD_TIME] = t;
    memcpy(record + RECORD_R_HAT, rHat, 3 * sizeof(double));
    memcpy(record + RECORD_V, V, (line->width - RECORD_V) * sizeof(double));
    return true;
}

const double *delayInEffect(DelayLine *line, double t, double delay) {
    size_t i = line->count;
    if (i == 0) {
        return NULL;
    }
    while (i > 0 && !(recordAt(line, i - 1)[RECORD_TIME] <= t - delay + DELAY_TOLERANCE)) {
        i--;
    }
    if (i > 1) {                /* the newest record in effect is i - 1: drop the older ones */
        line->head = (line->head + i - 1) % line->capacity;
        line->count -= i - 1;
    }
    return recordAt(line, 0);
}

bool delayCopy(const ModelInstance *comp, DelayLine *dst, const DelayLine *src) {
    *dst = *src;
    dst->records = NULL;
    dst->capacity = dst->head = dst->count = 0;
    if (src->count == 0) {
        return true;
    }
    dst->records = allocateMemory(comp, src->count * src->width, sizeof(double));
    if (!dst->records) {
        return false;
    }
    for (size_t i = 0; i < src->count; i++) {
        memcpy(dst->records + i * src->width, recordAt(src, i), src->width * sizeof(double));
    }
    dst->capacity = dst->count = src->count;
    return true;
}
