/* e-puck1 (dsPIC30F6014A) with GCtronic's e-puck library (docs/firmware.md), built against the library's own
 * headers: motors and LEDs from motor_led/advance_one_timer, IR and ambient light from a_d/advance_ad_scan.
 *
 * The control cycle never runs in interrupt context.  The library's agendas run inside the Timer2 interrupt,
 * which also steps the motors; a whole control step there would stall the wheels and starve the ADC.  So the
 * agenda only raises a flag every 100 ms and the main loop steps the controller. */
#include "motor_led/e_epuck_ports.h"
#include "motor_led/e_init_port.h"
#include "motor_led/advance_one_timer/e_agenda.h"
#include "motor_led/advance_one_timer/e_led.h"
#include "motor_led/advance_one_timer/e_motors.h"
#include "a_d/advance_ad_scan/e_ad_conv.h"
#include "a_d/advance_ad_scan/e_prox.h"
#include "hevo_hal.h"
#include "controller.h"

#define AGENDA_100MS 1000 /* e_activate_agenda counts in 0.1 ms */

static const unsigned int IR_INDEX[4] = HEVO_IR_INDEX;
static volatile uint8_t due;

static void tick(void) { due = 1; }

void hal_init(void)
{
    e_init_port();
    e_init_motors();
    e_init_ad_scan(ALL_ADC); /* IR, ambient light and accelerometer, not the microphones only */
    e_calibrate_ir();
}

void hal_read(int16_t prox[4], int16_t ambient[2])
{
    uint8_t k;
    for (k = 0; k < 4; k++) {
        prox[k] = (int16_t)e_get_calibrated_prox(IR_INDEX[k]);
    }
    ambient[0] = (int16_t)e_get_ambient_light(HEVO_AMBIENT_LEFT);
    ambient[1] = (int16_t)e_get_ambient_light(HEVO_AMBIENT_RIGHT);
}

uint8_t hal_near_robot(void) { return 0; }

void hal_set_speed(int16_t left, int16_t right)
{
    e_set_speed_left(left);
    e_set_speed_right(right);
}

void hal_run_every_100ms(void (*cycle)(void))
{
    e_activate_agenda(tick, AGENDA_100MS);
    e_start_agendas_processing();
    for (;;) {
        if (due) {
            due = 0;
            cycle();
        }
    }
}

void hal_push_button(void) { e_set_body_led(1); }
