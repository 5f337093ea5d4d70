#ifndef SCHEDULE_H
#define SCHEDULE_H

/* The controller's built-in TDMA schedule: K UEs served round-robin, one slot each. The Python
   reference (controller/) follows the same rule. */

#include <stdint.h>

/* the UE (1..K) whose slot holds the time t */
int64_t slotUe(double t, uint64_t K, double slot);

#endif /* SCHEDULE_H */
