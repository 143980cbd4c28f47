/* e-puck1 (dsPIC30F6014A) with GCtronic's e-puck library (REFERENCE.md §1): motors, calibrated IR, ambient
 * light, and the agenda that calls the controller every 100 ms (cycle in 0.1 ms units). */
#include "e_epuck_ports.h"
#include "e_init_port.h"
#include "e_motors.h"
#include "e_ad_conv.h"
#include "e_prox.h"
#include "e_agenda.h"
#include "e_led.h"
#include "../../hevo_hal.h"

static const int IR_INDEX[4] = {0, 2, 5, 7}; /* hevo order: front right, right, left, front left */

void hal_init(void)
{
    e_init_port();
    e_init_motors();
    e_init_ad_scan(ALL_ADC);
    e_calibrate_ir();
}

void hal_read(int16_t prox[4], int16_t ambient[2])
{
    int k;
    for (k = 0; k < 4; k++) {
        prox[k] = (int16_t)e_get_calibrated_prox(IR_INDEX[k]);
    }
    ambient[0] = (int16_t)e_get_ambient_light(5);
    ambient[1] = (int16_t)e_get_ambient_light(2);
}

uint8_t hal_near_robot(void) { return 0; }

void hal_set_speed(int16_t left, int16_t right)
{
    e_set_speed_left(left);
    e_set_speed_right(right);
}

void hal_run_every_100ms(void (*cycle)(void))
{
    e_activate_agenda(cycle, 1000);
    e_start_agendas_processing();
    for (;;) {
    }
}

void hal_push_button(void) { e_set_body_led(1); }
