#ifndef E_LED_H
#define E_LED_H
void e_set_led(unsigned int led_number, unsigned int value);
void e_set_body_led(unsigned int value);
#endif
