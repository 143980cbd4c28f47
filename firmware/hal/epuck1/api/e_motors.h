#ifndef E_MOTORS_H
#define E_MOTORS_H
void e_init_motors(void);
void e_set_speed_left(int motor_speed);
void e_set_speed_right(int motor_speed);
#endif
