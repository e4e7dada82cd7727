# The GVSoC build (included by the Makefile): GAP8 bare metal, FC + cluster,
# Xpulp kernels (XPULP=2, 1 or 0 below). Without LAYER the whole network
# runs; a plan that stages from L3 gets the net-l3 variant: the weights, the
# input and the plan's rows go from flash (readfs) to the HyperRAM and L2 at
# start-up, the FC drives the cluster's L3 -> L2 staging reads through the
# uDMA (hyper_gvsoc.c, flash_gvsoc.c, rows_gvsoc.c; docs/gvsoc.md "L3").
# With LAYER=i layer i runs alone on the L2 image the host build wrote
# before it (gvsoc-images), the weights it stages from L3 already in L2:
# the L3 -> L2 staging time is not part of that run. run-gvsoc-layers runs
# every layer so and prints the lines of one whole run. GVSOC_SDK unset:
# the run targets say so and succeed without running anything.
GVSOC_SDK ?=
LAYER ?=
XPULP ?= 2
GV_STACK_BYTES = 2048
GV_STACK0_BYTES = 6144
# CLOCKS=reset keeps the FLLs at their reset values (cluster ~72 MHz, SoC
# ~50 MHz in the model): L2 and DMA latencies in cluster cycles depend on the ratio.
CLOCKS ?= target
ifeq ($(CLOCKS),reset)
  GV_CLOCKS = FLLs at reset
  GV_CLOCK_DEFS = -DWREN_GVSOC_RESET_CLOCKS
else
  GV_CLOCKS = FC/SoC 249.8 MHz and cluster 174.8 MHz (FLLs in open loop)
endif
GV_ROOT = build/gvsoc/x$(XPULP)-$(CLOCKS)
GV_CFLAGS = -std=c99 -O2 -DWREN_GVSOC $(WARN) $(RV_ARCH) -ffreestanding -ffunction-sections -fdata-sections -isystem $(PICOLIBC)/include \
  -Ishim/gvsoc -I. -Ishim -DWREN_GVSOC_STACK_BYTES=$(GV_STACK_BYTES) \
  -DWREN_GVSOC_STACK0_BYTES=$(GV_STACK0_BYTES) \
  '-DWREN_GVSOC_CLOCKS="$(GV_CLOCKS)"' $(GV_CLOCK_DEFS)
# XPULP=2: SIMD dot products in hardware loops with post-increment loads
# (xpulp_loops.h); 1: SIMD dot products in C loops; 0: plain C.
ifneq ($(XPULP),0)
  GV_CFLAGS += -DWREN_XPULP
endif
ifeq ($(XPULP),2)
  GV_CFLAGS += -DWREN_XPULP_LOOPS
endif
GV_LDFLAGS = -nostdlib -nostartfiles -T shim/gvsoc/gvsoc.ld -Wl,--no-warn-rwx-segments -Wl,--gc-sections \
  -L$(PICOLIBC)/lib/$(RV_MULTI) -lc -lgcc
GV_COMMON = kernels.c print.c shim/gvsoc/pmsis_gvsoc.c shim/gvsoc/dma_gvsoc.c shim/gvsoc/hyper_gvsoc.c
GV_COMMON_OBJS = $(patsubst %.c,$(GV_ROOT)/common/%.o,$(GV_COMMON)) $(GV_ROOT)/common/crt0_gvsoc.o
NUM_LAYERS = $(shell sed -n 's/^\#define WREN_NUM_LAYERS \([0-9]*\).*/\1/p' net_config.h)
L3_BYTES = $(shell sed -n 's/^\#define WREN_L3_BYTES \([0-9]*\).*/\1/p' net_config.h)

ifeq ($(LAYER)$(L3_BYTES),0)
  GV_VARIANT = $(GV_ROOT)/net$(VARIANT)
  GV_DEFS = $(MAIN_FLAGS)
  GV_OWN = main.c network.c network_data.c constants.c weights.c input.c post.c post_config.c \
    shim/gvsoc/l2_area_bss.c shim/gvsoc/port_gvsoc.c
  GV_OWN_OBJS = $(patsubst %.c,$(GV_VARIANT)/%.o,$(GV_OWN))
else ifeq ($(LAYER),)
  # Staging from L3: the weights and the input come from flash (readfs:
  # the host build's l3.bin and l2-initial.bin, flash_gvsoc.c), the area
  # is sized to what the plan touches (l2-used), and the HyperRAM is real.
  # The plan's rows wait in the HyperRAM too (rows_gvsoc.c).
  GV_VARIANT = $(GV_ROOT)/net-l3$(VARIANT)
  GV_DEFS = $(MAIN_FLAGS) -DWREN_PORT_LOADS_L2 -DWREN_ROWS_WINDOW
  GV_L3_OWN = main.c network.c network_data.c post.c post_config.c shim/gvsoc/port_gvsoc.c \
    shim/gvsoc/l2_area_bss.c shim/gvsoc/flash_gvsoc.c shim/gvsoc/rows_gvsoc.c
  GV_L3_OBJS = $(patsubst %.c,$(GV_VARIANT)/%.o,$(GV_L3_OWN))
  GV_OWN_OBJS = $(GV_L3_OBJS)
  GV_READFS = build/gvsoc/l2/l3.bin build/gvsoc/l2/l2-initial.bin $(GV_VARIANT)/tiles.bin \
    $(GV_VARIANT)/transfers.bin
else
  GV_VARIANT = $(GV_ROOT)/layer$(LAYER)$(VARIANT)
  GV_DEFS = $(MAIN_FLAGS) -DWREN_LAYER_ONLY=$(LAYER) -DWREN_L2_PRELOADED
  GV_OWN = main.c network.c network_data.c shim/gvsoc/port_gvsoc.c
  GV_IMAGE = build/gvsoc/l2/l2-before-$(LAYER).bin
  GV_OWN_OBJS = $(patsubst %.c,$(GV_VARIANT)/%.o,$(GV_OWN)) $(GV_VARIANT)/l2_area.o
endif
GV_ELF = $(GV_VARIANT)/app.elf

$(GV_ROOT)/common/%.o: %.c $(HEADERS) $(wildcard shim/gvsoc/*.h)
	@mkdir -p $(@D)
	$(RV_CC) $(GV_CFLAGS) -c $< -o $@
$(GV_ROOT)/common/crt0_gvsoc.o: shim/gvsoc/crt0_gvsoc.S
	@mkdir -p $(@D)
	$(RV_CC) $(GV_CFLAGS) -c $< -o $@
$(GV_VARIANT)/%.o: %.c $(HEADERS) $(wildcard shim/gvsoc/*.h)
	@mkdir -p $(@D)
	$(RV_CC) $(GV_CFLAGS) $(GV_DEFS) -c $< -o $@
ifneq ($(GV_L3_OBJS),)
# The sizes the host build measured (gvsoc_l3_build.h); the rows as the
# RV32 compiler laid them out, for the flash.
$(GV_L3_OBJS): $(GV_VARIANT)/%.o: %.c build/gvsoc/l2/.done $(HEADERS) $(wildcard shim/gvsoc/*.h)
	@mkdir -p $(@D)
	$(RV_CC) $(GV_CFLAGS) $(GV_DEFS) -include build/gvsoc/l2/gvsoc_l3_build.h -c $< -o $@
$(GV_VARIANT)/tiles.bin $(GV_VARIANT)/transfers.bin: $(GV_VARIANT)/%.bin: $(GV_VARIANT)/network_data.o
	riscv64-unknown-elf-objcopy -O binary -j .rodata.wren_$* $< $@
build/gvsoc/l2/l3.bin build/gvsoc/l2/l2-initial.bin: build/gvsoc/l2/.done ;
endif
$(GV_VARIANT)/l2_area.o: shim/gvsoc/l2_area.S build/gvsoc/l2/.done
	@mkdir -p $(@D)
	$(RV_CC) $(GV_CFLAGS) '-DWREN_L2_IMAGE="$(GV_IMAGE)"' \
	  -DWREN_L2_LO=$$(cat build/gvsoc/l2/l2-before-$(LAYER).lo) -c $< -o $@
$(GV_ELF): $(GV_COMMON_OBJS) $(GV_OWN_OBJS) shim/gvsoc/gvsoc.ld
	$(RV_CC) $(RV_ARCH) $(filter %.o,$^) $(GV_LDFLAGS) -o $@
	@! riscv64-unknown-elf-objdump -d $@ | grep -qE '\s(amo[a-z.]+|lr\.w|sc\.w)\s' || \
	  (echo "error: $@ contains atomic instructions, which GAP8 lacks"; rm -f $@; false)

# The L2 image before every layer, from the host build (wren run's bits).
GV_SNAP = build/gvsoc/snapshot
gvsoc-images: build/gvsoc/l2/.done
build/gvsoc/l2/.done: $(HOST_OBJS) main.c $(HEADERS) shim/gvsoc/snapshot_host.c
	@mkdir -p $(GV_SNAP) build/gvsoc/l2
	$(HOST_CC) $(HOST_CFLAGS) -DWREN_SNAPSHOT -c network.c -o $(GV_SNAP)/network.o
	$(HOST_CC) $(HOST_CFLAGS) -DWREN_SNAPSHOT '-DWREN_SNAPSHOT_DIR="build/gvsoc/l2"' \
	  -c shim/gvsoc/snapshot_host.c -o $(GV_SNAP)/snapshot_host.o
	$(HOST_CC) $(HOST_CFLAGS) -c main.c -o $(GV_SNAP)/main.o
	$(HOST_CC) -no-pie -pthread $(filter-out $(HOST_DIR)/network.o,$(HOST_OBJS)) \
	  $(GV_SNAP)/network.o $(GV_SNAP)/snapshot_host.o $(GV_SNAP)/main.o -o $(GV_SNAP)/app
	./$(GV_SNAP)/app > $(GV_SNAP)/run.txt
	@touch $@

build-gvsoc: $(GV_ELF)
	@echo "built $(GV_ELF)"

ifeq ($(GVSOC_SDK),)
run-gvsoc run-gvsoc-layers:
	@echo "skipped: GVSOC_SDK is not set (a gap_sdk tree with GVSoC built: docs/gvsoc.md)"
else
run-gvsoc: $(GV_ELF) $(GV_READFS)
	bash shim/gvsoc/run_gvsoc.sh $(GV_ELF) $(GV_READFS)

# Every layer alone; the per-layer lines of all runs, then their total.
run-gvsoc-layers:
	@mkdir -p $(GV_ROOT) && rm -f $(GV_ROOT)/layers$(VARIANT).txt
	@for i in $$(seq 0 $$(($(NUM_LAYERS) - 1))); do \
	  if ! $(MAKE) -s build-gvsoc LAYER=$$i > $(GV_ROOT)/layer$$i$(VARIANT).txt 2>&1; then \
	    if grep -q "overflowed" $(GV_ROOT)/layer$$i$(VARIANT).txt; then \
	      echo "layer $$i $$(grep -m1 "^layer $$i " build/gvsoc/snapshot/run.txt | cut -d' ' -f3) not-measured: its L2 image and the code do not fit below the ROM's boot data" >> $(GV_ROOT)/layers$(VARIANT).txt; \
	      continue; \
	    fi; \
	    cat $(GV_ROOT)/layer$$i$(VARIANT).txt; exit 1; \
	  fi; \
	  $(MAKE) -s run-gvsoc LAYER=$$i > $(GV_ROOT)/layer$$i$(VARIANT).txt || { cat $(GV_ROOT)/layer$$i$(VARIANT).txt; exit 1; }; \
	  grep -E '^(layer|dump) ' $(GV_ROOT)/layer$$i$(VARIANT).txt >> $(GV_ROOT)/layers$(VARIANT).txt; \
	  grep -m1 '^clock: ' $(GV_ROOT)/layer$$i$(VARIANT).txt > $(GV_ROOT)/clock$(VARIANT).txt; \
	done
	@cat $(GV_ROOT)/clock$(VARIANT).txt >> $(GV_ROOT)/layers$(VARIANT).txt
	@awk '/^layer .* cycles /{t += $$5} END {print "total cycles " t}' $(GV_ROOT)/layers$(VARIANT).txt >> $(GV_ROOT)/layers$(VARIANT).txt
	@echo "note: each layer ran alone on the L2 contents before it (L3 staging not included)"
	@cat $(GV_ROOT)/layers$(VARIANT).txt
endif
