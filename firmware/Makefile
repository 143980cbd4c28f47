# `make firmware` (from the top level) or `make -C firmware GEN=DIR`: every build of a generated controller.
#
#   GEN=DIR        the output of `hevo export` (default ../export/tmaze-hybrid)
#   EPUCK2_LIB=DIR a checkout of the e-puck2 main-processor library with its submodules: link a flashable
#                  e-puck2 image (else a bare-metal footprint ELF)
#   XC16=DIR       Microchip XC16: build the e-puck1 image, with EPUCK1_LIB=DIR, a checkout of GCtronic's
#                  e-puck library (the folder that holds library/)
#
# Targets: host (equivalence harness), avr (ATmega2560 proxy: 8 KB SRAM, 16-bit int, like the dsPIC),
# epuck2, epuck1, check-hal (both HALs against the real libraries; docs/firmware.md).
GEN ?= ../export/tmaze-hybrid
BUILD ?= build
EPUCK2_LIB ?=
XC16 ?=
EPUCK1_LIB ?=
STRICT := -std=c99 -Wall -Wextra -Werror -pedantic
TREE_C := $(wildcard $(GEN)/hevo_*.c)
HARNESS_DEFS = -include $(GEN)/controller.h -DHEVO_H='"controller.h"' -DHEVO_INIT=hevo_init -DHEVO_STEP=hevo_step \
	-DHEVO_OFFLINE=hevo_offline -DHEVO_IR=hevo_ir_input -DHEVO_FLASH=hevo_flash -DHEVO_N=HEVO_N_SENSORS \
	-DHEVO_STATE_DIGEST -DHEVO_DIGEST=hevo_state_digest -DHEVO_TABLES=hevo_table_digest -DHEVO_SPS=hevo_steps_per_s \
	-DHARNESS_SEED=1u -DHARNESS_STEPS=10000u -I$(GEN)
CM4 := -mcpu=cortex-m4 -mthumb -Os -ffreestanding -nostdlib -nostartfiles -fno-tree-loop-distribute-patterns

# The e-puck library's sources an on-board controller links: the lists of its own projects
# (program/DemoGCtronic-complete) less what hevo does not use (camera, sound, Bluetooth, remote control).
# e_init_port probes the accelerometer over I2C; the ADC interrupt fills the accelerometer's buffer too.
EPUCK1_SRC = $(addprefix $(EPUCK1_LIB)/library/, motor_led/e_init_port.c motor_led/advance_one_timer/e_agenda.c \
	motor_led/advance_one_timer/e_motors.c motor_led/advance_one_timer/e_led.c a_d/advance_ad_scan/e_ad_conv.c \
	a_d/advance_ad_scan/e_prox.c a_d/advance_ad_scan/e_acc.c acc_gyro/e_lsm330.c I2C/e_I2C_protocol.c \
	I2C/e_I2C_master_module.c utility/utility.c)
# e_activate_agenda allocates its list with malloc: the heap the library's projects give it
EPUCK1_LD = -Wl,--script=p30F6014A.gld,--heap=128,--stack=512

.PHONY: all host avr epuck2 epuck1 check-hal clean check-gen print-epuck1-src
all: check-gen host avr epuck2 epuck1

check-gen:
	@test -n "$(TREE_C)" || { echo "no generated controller in $(GEN): run hevo export first"; exit 2; }

$(BUILD):
	mkdir -p $(BUILD)

host: check-gen | $(BUILD)
	gcc $(STRICT) -O2 $(HARNESS_DEFS) $(TREE_C) harness/equiv.c harness/host.c -o $(BUILD)/equiv-host
	@echo "built $(BUILD)/equiv-host (seed steps) — prints the hash codegen/harness.py compares"

avr: check-gen | $(BUILD)
	avr-gcc -mmcu=atmega2560 $(STRICT) -Os -I$(GEN) $(TREE_C) control_loop.c hal/null/hal_null.c -o $(BUILD)/firmware-atmega2560.elf
	avr-size $(BUILD)/firmware-atmega2560.elf
	avr-gcc -mmcu=atmega2560 $(STRICT) -Os -DHARNESS_CYCLES $(HARNESS_DEFS) $(TREE_C) harness/equiv.c harness/avr.c \
		-o $(BUILD)/equiv-avr.elf

epuck2: check-gen | $(BUILD)
ifeq ($(EPUCK2_LIB),)
	arm-none-eabi-gcc $(CM4) $(STRICT) -I$(GEN) -I. $(TREE_C) control_loop.c hal/null/hal_null.c hal/null/startup_cm4.c \
		harness/cm4_vectors.S -T harness/cm4.ld -lgcc -o $(BUILD)/firmware-epuck2-footprint.elf
	arm-none-eabi-size $(BUILD)/firmware-epuck2-footprint.elf
	@echo "EPUCK2_LIB= not given: built the bare-metal footprint ELF (RAM capped at 8 KB by the linker script)"
else
	mkdir -p $(BUILD)/epuck2
	$(MAKE) -C $(BUILD)/epuck2 -f $(abspath epuck2.mk) EPUCK2_LIB=$(abspath $(EPUCK2_LIB)) GEN=$(abspath $(GEN)) \
		FIRMWARE=$(abspath .)
	@echo "flash $(abspath $(BUILD))/epuck2/build/hevo.elf (docs/firmware.md)"
endif

epuck1: check-gen | $(BUILD)
ifeq ($(XC16),)
	@echo "XC16= not given: skipping the e-puck1 image (the ATmega2560 proxy build checks 16-bit int instead)"
else
	@test -d "$(EPUCK1_LIB)/library" || { echo "EPUCK1_LIB=$(EPUCK1_LIB): expected a checkout of GCtronic's e-puck library (with library/)"; exit 2; }
	$(XC16)/bin/xc16-gcc -mcpu=30F6014A -O2 -I$(GEN) -I. -I$(EPUCK1_LIB)/library $(TREE_C) control_loop.c hal/epuck1/hal_epuck1.c \
		$(EPUCK1_SRC) $(EPUCK1_LD) -o $(BUILD)/firmware-epuck1.elf
	$(XC16)/bin/xc16-bin2hex $(BUILD)/firmware-epuck1.elf
	@echo "flash $(abspath $(BUILD))/firmware-epuck1.hex (docs/firmware.md)"
endif

# The HALs against the real libraries' headers: the e-puck1 one with avr-gcc (16-bit int, as XC16; a stand-in
# for Microchip's device header, which the library's headers include), the e-puck2 one with the library's
# include folders.  tools/check_firmware.py runs this and checks the e-puck1 link list.
check-hal: check-gen | $(BUILD)
	@test -d "$(EPUCK1_LIB)/library" || { echo "check-hal needs EPUCK1_LIB=DIR (GCtronic's e-puck library)"; exit 2; }
	@test -f "$(EPUCK2_LIB)/Makefile" || { echo "check-hal needs EPUCK2_LIB=DIR (the e-puck2 library)"; exit 2; }
	avr-gcc -mmcu=atmega2560 $(STRICT) -fsyntax-only -I$(GEN) -I. -Ihal/epuck1/syntax -isystem $(EPUCK1_LIB)/library \
		hal/epuck1/hal_epuck1.c
	$(MAKE) -s epuck2
	@echo "both HALs build against the real libraries"

print-epuck1-src:
	@echo $(EPUCK1_SRC)

clean:
	rm -rf $(BUILD)
