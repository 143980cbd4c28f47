#ifndef E_AGENDA_H
#define E_AGENDA_H
int e_activate_agenda(void (*func)(void), int cycle);
void e_start_agendas_processing(void);
#endif
