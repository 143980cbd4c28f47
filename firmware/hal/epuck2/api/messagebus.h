#ifndef MESSAGEBUS_H
#define MESSAGEBUS_H
#include "ch.h"
typedef struct { int opaque; } messagebus_t;
void messagebus_init(messagebus_t *bus, void *lock, void *condvar);
#endif
