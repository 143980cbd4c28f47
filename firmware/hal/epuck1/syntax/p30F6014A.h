/* Stand-in for Microchip's device header, for `tools/check_firmware.py` only: it lets the e-puck1 HAL be
 * checked with avr-gcc (16-bit int, like XC16) against the real e-puck library headers, which include this
 * file.  It declares nothing: the HAL uses no register, and a real build takes XC16's own header. */
