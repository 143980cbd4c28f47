#ifndef HAL_H
#define HAL_H
void halInit(void);
#endif
