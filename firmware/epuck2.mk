# The flashable e-puck2 image, run by `make epuck2 EPUCK2_LIB=DIR` from a build folder of its own (the library's
# rules write build/ and two empty libssp archives into the current folder).  This is the layout of the
# library's Project_template/Makefile: set PROJECT, GLOBAL_PATH, CSRC and INCDIR, then include the library's
# Makefile, which keeps its own compiler options (-O2, -fno-strict-aliasing, -fstack-protector-all, -L .).
PROJECT = hevo
GLOBAL_PATH = $(EPUCK2_LIB)
CSRC += $(wildcard $(GEN)/hevo_*.c) $(FIRMWARE)/control_loop.c $(FIRMWARE)/hal/epuck2/hal_epuck2.c
INCDIR += $(GEN) $(FIRMWARE)
include $(GLOBAL_PATH)/Makefile
# Debian's arm-none-eabi newlib leaves _exit, _kill and _getpid to the application: take them from libnosys.
ULIBS += -lc -lnosys
