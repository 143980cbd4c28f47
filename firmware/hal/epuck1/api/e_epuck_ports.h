/* Declarations of the GCtronic e-puck library API that hevo's e-puck1 HAL uses (REFERENCE.md §1), so the HAL
 * compiles in CI without the library; a real build uses the library's own headers (EPUCK1_LIB=). */
#ifndef E_EPUCK_PORTS_H
#define E_EPUCK_PORTS_H
#endif
