/* Declarations of the ChibiOS and e-puck2 library API that hevo's e-puck2 HAL uses (REFERENCE.md §1), so the
 * HAL compiles in CI without the library; a real build uses the library's headers (EPUCK2_LIB=). */
#ifndef CH_H
#define CH_H
#include <stdint.h>
typedef uint32_t systime_t;
typedef struct { int opaque; } mutex_t;
typedef struct { int opaque; } condition_variable_t;
#define MUTEX_DECL(name) mutex_t name
#define CONDVAR_DECL(name) condition_variable_t name
#define MS2ST(msec) ((systime_t)(msec) * 10u)
void chSysInit(void);
systime_t chVTGetSystemTime(void);
systime_t chThdSleepUntilWindowed(systime_t prev, systime_t next);
void chThdSleepMilliseconds(uint32_t msec);
#endif
