# `make firmware` (from the top level) or `make -C firmware GEN=DIR`: every build of a generated controller.
#
#   GEN=DIR        the output of `hevo export` (default ../export/tmaze-hybrid)
#   EPUCK2_LIB=DIR your e-puck2 library checkout: link a flashable e-puck2 image (else a bare-metal footprint ELF)
#   XC16=DIR       Microchip XC16: build the e-puck1 image (with EPUCK1_LIB=DIR, GCtronic's library)
#
# Targets: host (equivalence harness), avr (ATmega2560 proxy: 8 KB SRAM, 16-bit int, like the dsPIC),
# epuck2, epuck1, check-hal (both HALs compile against the documented library API).
GEN ?= ../export/tmaze-hybrid
BUILD ?= build
EPUCK2_LIB ?=
XC16 ?=
EPUCK1_LIB ?=
STRICT := -std=c99 -Wall -Wextra -Werror -pedantic
TREE_C := $(wildcard $(GEN)/hevo_*.c)
HARNESS_DEFS = -include $(GEN)/controller.h -DHEVO_H='"controller.h"' -DHEVO_INIT=hevo_init -DHEVO_STEP=hevo_step \
	-DHEVO_OFFLINE=hevo_offline -DHEVO_IR=hevo_ir_input -DHEVO_FLASH=hevo_flash -DHEVO_N=HEVO_N_SENSORS \
	-DHARNESS_SEED=1u -DHARNESS_STEPS=10000u -I$(GEN)
CM4 := -mcpu=cortex-m4 -mthumb -Os -ffreestanding -nostdlib -nostartfiles -fno-tree-loop-distribute-patterns

.PHONY: all host avr epuck2 epuck1 check-hal clean check-gen
all: check-gen host avr epuck2 epuck1 check-hal

check-gen:
	@test -n "$(TREE_C)" || { echo "no generated controller in $(GEN): run hevo export first"; exit 2; }

$(BUILD):
	mkdir -p $(BUILD)

host: check-gen | $(BUILD)
	gcc $(STRICT) -O2 $(HARNESS_DEFS) $(TREE_C) harness/equiv.c harness/host.c -o $(BUILD)/equiv-host
	@echo "built $(BUILD)/equiv-host (seed steps) — prints the hash codegen/harness.py compares"

avr: check-gen | $(BUILD)
	avr-gcc -mmcu=atmega2560 $(STRICT) -Os -I$(GEN) $(TREE_C) main.c hal/null/hal_null.c -o $(BUILD)/firmware-atmega2560.elf
	avr-size $(BUILD)/firmware-atmega2560.elf
	avr-gcc -mmcu=atmega2560 $(STRICT) -Os -DHARNESS_CYCLES $(HARNESS_DEFS) $(TREE_C) harness/equiv.c harness/avr.c \
		-o $(BUILD)/equiv-avr.elf

epuck2: check-gen | $(BUILD)
ifeq ($(EPUCK2_LIB),)
	arm-none-eabi-gcc $(CM4) $(STRICT) -I$(GEN) $(TREE_C) main.c hal/null/hal_null.c hal/null/startup_cm4.c \
		harness/cm4_vectors.S -T harness/cm4.ld -lgcc -o $(BUILD)/firmware-epuck2-footprint.elf
	arm-none-eabi-size $(BUILD)/firmware-epuck2-footprint.elf
	@echo "EPUCK2_LIB= not given: built the bare-metal footprint ELF (RAM capped at 8 KB by the linker script)"
else
	$(MAKE) -C $(EPUCK2_LIB) -f $(abspath epuck2.mk) GEN=$(abspath $(GEN)) FIRMWARE=$(abspath .) \
		BUILD=$(abspath $(BUILD))/epuck2
endif

epuck1: check-gen | $(BUILD)
ifeq ($(XC16),)
	@echo "XC16= not given: skipping the e-puck1 image (the ATmega2560 proxy build checks 16-bit int instead)"
else
	$(XC16)/bin/xc16-gcc -mcpu=30F6014A -O2 -I$(GEN) -Ihal/epuck1/api $(addprefix -I,$(wildcard $(EPUCK1_LIB)/*/)) \
		$(TREE_C) main.c hal/epuck1/hal_epuck1.c $(wildcard $(EPUCK1_LIB)/*/*.c) -o $(BUILD)/firmware-epuck1.elf
	$(XC16)/bin/xc16-bin2hex $(BUILD)/firmware-epuck1.elf
endif

check-hal: | $(BUILD)
	gcc $(STRICT) -fsyntax-only -Ihal/epuck1/api hal/epuck1/hal_epuck1.c
	arm-none-eabi-gcc $(CM4) $(STRICT) -fsyntax-only -Ihal/epuck2/api hal/epuck2/hal_epuck2.c
	@echo "both HALs compile against the documented library API"

clean:
	rm -rf $(BUILD)
