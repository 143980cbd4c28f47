#ifndef E_PROX_H
#define E_PROX_H
void e_calibrate_ir(void);
int e_get_prox(unsigned int sensor_number);
int e_get_calibrated_prox(unsigned int sensor_number);
int e_get_ambient_light(unsigned int sensor_number);
#endif
