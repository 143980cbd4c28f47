/* e-puck2 (STM32F407) with the e-puck2 main-processor library (ChibiOS; docs/firmware.md), started as the
 * library's own main.c starts it: HAL, kernel, memory protection, the message bus the sensors publish on. */
#include <stdint.h>
#include "ch.h"
#include "hal.h"
#include "memory_protection.h"
#include "msgbus/messagebus.h"
#include "sensors/proximity.h"
#include "motors.h"
#include "leds.h"
#include "hevo_hal.h"
#include "controller.h"

messagebus_t bus; /* the robot-wide bus the library's main.h declares */
MUTEX_DECL(bus_lock);
CONDVAR_DECL(bus_condvar);

/* -fstack-protector-all (the library's default options) needs a guard and a handler */
uintptr_t __stack_chk_guard = 0xe2dee396u;
void __stack_chk_fail(void);
void __stack_chk_fail(void)
{
    left_motor_set_speed(0);
    right_motor_set_speed(0);
    chSysHalt("stack smashing detected");
}

static const unsigned int IR_INDEX[4] = HEVO_IR_INDEX;

void hal_init(void)
{
    halInit();
    chSysInit();
    mpu_init();
    messagebus_init(&bus, &bus_lock, &bus_condvar);
    motors_init();
    proximity_start(FAST_UPDATE);
    calibrate_ir();
}

void hal_read(int16_t prox[4], int16_t ambient[2])
{
    uint8_t k;
    for (k = 0; k < 4; k++) {
        prox[k] = (int16_t)get_calibrated_prox(IR_INDEX[k]);
    }
    ambient[0] = (int16_t)get_ambient_light(HEVO_AMBIENT_LEFT);
    ambient[1] = (int16_t)get_ambient_light(HEVO_AMBIENT_RIGHT);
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
        chThdSleepUntilWindowed(t0, t0 + MS2ST(HEVO_CONTROL_PERIOD_MS));
    }
}

void hal_push_button(void) { set_body_led(1); }
