# cocotb test bench of a chebrdf vector set's unit, the Python model as reference
# (docs/interop.md). From a shell with the venv's cocotb and chebrdf on PATH:
#
#   chebrdf export --count 16 --out /tmp/vec [configuration flags]
#   make -C examples/cocotb SIM=icarus VECTORS=/tmp/vec      # or SIM=verilator
#
# The test's verdict is in results.xml (cocotb's make exits 0 either way; `make check`
# fails when a test failed).
SIM ?= icarus
TOPLEVEL_LANG = verilog
ifndef VECTORS
$(error set VECTORS=DIR, a vector set written by chebrdf export)
endif
VECTORS := $(abspath $(VECTORS))
HERE := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))
RTL := $(abspath $(HERE)../../rtl_model)
VERILOG_SOURCES = $(abspath $(HERE)../hdl/brdf_top.v) $(filter-out %/tb_brdf.v,$(wildcard $(RTL)/*.v))
TOPLEVEL = brdf_top
MODULE = test_brdf
SIM_BUILD ?= sim_build_$(SIM)
# FAULT_PLUSARGS: fault injection for the tests of this bench (+flip_out_at=K, examples/hdl).
PLUSARGS += +vectors=$(VECTORS) $(FAULT_PLUSARGS)
export CHEBRDF_VECTORS := $(VECTORS)
export PYTHONPATH := $(HERE):$(PYTHONPATH)

ifeq ($(SIM),icarus)
COMPILE_ARGS += -g2012 -I$(VECTORS)
else ifeq ($(SIM),verilator)
# The lint warnings stay printed but do not stop the build (the RTL is lint-clean under
# the cosim's flags; cocotb's --public-flat-rw adds its own).
EXTRA_ARGS += -I$(VECTORS) -Wno-fatal
BUILD_ARGS += -j 2
endif

include $(shell cocotb-config --makefiles)/Makefile.sim

.PHONY: check
check: $(COCOTB_RESULTS_FILE)
	@if grep -q "<failure" $(COCOTB_RESULTS_FILE); then echo "FAIL: see $(COCOTB_RESULTS_FILE)"; exit 1; fi
