#ifndef LEDS_H
#define LEDS_H
void set_led(unsigned int led_number, unsigned int value);
void set_body_led(unsigned int value);
#endif
