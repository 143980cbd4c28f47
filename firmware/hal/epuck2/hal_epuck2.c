/* e-puck2 (STM32F407) with the e-puck2 library (ChibiOS; REFERENCE.md §1). */
#include "ch.h"
#include "hal.h"
#include "messagebus.h"
#include "sensors/proximity.h"
#include "motors.h"
#include "leds.h"
#include "../../hevo_hal.h"

messagebus_t bus;
MUTEX_DECL(bus_lock);
CONDVAR_DECL(bus_condvar);

static const int IR_INDEX[4] = {0, 2, 5, 7}; /* hevo order: front right, right, left, front left */

void hal_init(void)
{
    halInit();
    chSysInit();
    messagebus_init(&bus, &bus_lock, &bus_condvar);
    motors_init();
    proximity_start(0);
    calibrate_ir();
}

void hal_read(int16_t prox[4], int16_t ambient[2])
{
    int k;
    for (k = 0; k < 4; k++) {
        prox[k] = (int16_t)get_calibrated_prox((unsigned int)IR_INDEX[k]);
    }
    ambient[0] = (int16_t)get_ambient_light(5);
    ambient[1] = (int16_t)get_ambient_light(2);
}

uint8_t hal_near_robot(void) { return 0; }

void hal_set_speed(int16_t left, int16_t right)
{
    left_motor_set_speed(left);
    right_motor_set_speed(right);
}

void hal_run_every_100ms(void (*cycle)(void))
{
    for (;;) {
        systime_t t0 = chVTGetSystemTime();
        cycle();
        chThdSleepUntilWindowed(t0, t0 + MS2ST(100));
    }
}

void hal_push_button(void) { set_body_led(1); }
