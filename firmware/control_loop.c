/* The lean main loop: every 100 ms read the sensors, convert them to the network inputs the simulator
 * produced, step the trained tree, set the wheel speeds.  Nothing else runs: the controller keeps the RAM. */
#include <stdint.h>
#include "hevo_hal.h"
#include "controller.h"

static int16_t in_q12[HEVO_N_SENSORS];

void hevo_offline(uint8_t node)
{
    (void)node;
    hal_set_speed(0, 0);
    hal_push_button();
}

static void cycle(void)
{
    int16_t prox[4], ambient[2], out[3];
    uint8_t k;
    hal_read(prox, ambient);
    for (k = 0; k < 4; k++) {
        in_q12[HEVO_IN_IR_FRONT_RIGHT + k] = hevo_ir_input(prox[k]);
    }
    in_q12[HEVO_IN_LIGHT_LEFT] = hevo_flash(0, ambient[0]);
    in_q12[HEVO_IN_LIGHT_RIGHT] = hevo_flash(1, ambient[1]);
    in_q12[HEVO_IN_NEAR_ROBOT] = hal_near_robot() ? 4096 : 0;
    (void)hevo_step(in_q12, out);
    hal_set_speed(hevo_steps_per_s(out[0]), hevo_steps_per_s(out[1]));
}

int main(void)
{
    hal_init();
    hevo_init();
    hal_run_every_100ms(cycle);
    return 0;
}
