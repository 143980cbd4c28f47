/* The hardware abstraction the controller loop needs; one implementation per robot (hal/epuck1, hal/epuck2). */
#ifndef HEVO_HAL_IFACE_H
#define HEVO_HAL_IFACE_H
#include <stdint.h>

/* Motors, proximity sensors (with their calibration), LEDs. */
void hal_init(void);
/* Calibrated proximity of IR0 (-17 deg), IR2 (-90), IR5 (+90), IR7 (+17), in hevo's sensor order
 * (front right, right, left, front left), and the ambient light of IR5 and IR2 (left, right). */
void hal_read(int16_t prox[4], int16_t ambient[2]);
/* 1 while the teammate is sensed (range & bearing board, or a key press); 0 without the sensor. */
uint8_t hal_near_robot(void);
/* Wheel speeds in motor steps per second (+-1000). */
void hal_set_speed(int16_t left, int16_t right);
/* Runs `cycle` every 100 ms, forever. */
void hal_run_every_100ms(void (*cycle)(void));
/* The offline behaviour (push button): the robot's own routine, returns when it is done. */
void hal_push_button(void);
#endif
