#ifndef E_INIT_PORT_H
#define E_INIT_PORT_H
void e_init_port(void);
#endif
