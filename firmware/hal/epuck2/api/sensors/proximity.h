#ifndef PROXIMITY_H
#define PROXIMITY_H
void proximity_start(unsigned int calibration_mode);
void calibrate_ir(void);
int get_prox(unsigned int sensor_number);
int get_calibrated_prox(unsigned int sensor_number);
int get_ambient_light(unsigned int sensor_number);
#endif
