# Included from your e-puck2 library checkout (EPUCK2_LIB=) by `make epuck2`: the library's own build with
# hevo's sources added.  Follows the e-puck2_main-processor project layout (GLOBAL_PATH, CSRC, PROJECT).
PROJECT = hevo
GLOBAL_PATH = .
CSRC += $(wildcard $(GEN)/hevo_*.c) $(FIRMWARE)/main.c $(FIRMWARE)/hal/epuck2/hal_epuck2.c
INCDIR += $(GEN) $(FIRMWARE)
USE_OPT += -lc -lnosys
include $(GLOBAL_PATH)/Makefile.include
