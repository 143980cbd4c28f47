/* A HAL with no hardware: zero readings, speeds discarded, a fixed number of cycles.  Links the whole firmware
 * for footprint builds (the ATmega2560 proxy, the e-puck2 without its library) and for running it in a
 * simulator. */
#include "../../hevo_hal.h"

#ifndef NULL_HAL_CYCLES
#define NULL_HAL_CYCLES 100
#endif

volatile int16_t hal_last_speed[2];

void hal_init(void) {}

void hal_read(int16_t prox[4], int16_t ambient[2])
{
    int k;
    for (k = 0; k < 4; k++) {
        prox[k] = 0;
    }
    ambient[0] = ambient[1] = 4000;
}

uint8_t hal_near_robot(void) { return 0; }

void hal_set_speed(int16_t left, int16_t right)
{
    hal_last_speed[0] = left;
    hal_last_speed[1] = right;
}

void hal_run_every_100ms(void (*cycle)(void))
{
    int n;
    for (n = 0; n < NULL_HAL_CYCLES; n++) {
        cycle();
    }
}

void hal_push_button(void) {}
