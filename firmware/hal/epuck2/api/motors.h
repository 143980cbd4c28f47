#ifndef MOTORS_H
#define MOTORS_H
void motors_init(void);
void left_motor_set_speed(int speed);
void right_motor_set_speed(int speed);
#endif
