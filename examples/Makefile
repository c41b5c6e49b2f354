# SPDX-License-Identifier: MIT OR Apache-2.0
#
# Builds the C, C++ and Fortran drivers against libgranbed.a and runs them.
#
#   make -C examples          the archive (cargo decides whether it needs rebuilding), then
#                             every driver into examples/build/
#   make -C examples test     ... and runs them: the C, C++, Fortran and Rust deposit reports
#                             must be byte-identical (same metrics, same state hash), and so
#                             must the four contact-dynamics (CD) reports
#   make -C examples clean
#
# Variables: CC, CXX, FC (default gfortran), CARGO, BUILD (output directory), TARGET_DIR
# (cargo's target directory; default $CARGO_TARGET_DIR or ../target).

ROOT       := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))/..)
CARGO      ?= cargo
ifeq ($(origin FC),default)
FC         := gfortran
endif
BUILD      ?= $(ROOT)/examples/build
TARGET_DIR ?= $(or $(CARGO_TARGET_DIR),$(ROOT)/target)
LIB        := $(TARGET_DIR)/release/libgranbed.a
INC        := $(ROOT)/include

CFLAGS     ?= -std=c99 -O2 -Wall -Wextra -Wpedantic -Werror
CXXFLAGS   ?= -std=c++17 -O2 -Wall -Wextra -Wpedantic -Werror
FFLAGS     ?= -std=f2018 -O2 -Wall -Wextra -fimplicit-none -Werror
# The documented link line (docs/c-abi.md): the archive, then these flags, nothing else.
GB_LDFLAGS := -Wl,--gc-sections

PROGRAMS := $(BUILD)/deposit_c $(BUILD)/sweep_c $(BUILD)/deposit_cpp $(BUILD)/deposit_f \
            $(BUILD)/cd_c $(BUILD)/cd_cpp $(BUILD)/cd_f

.PHONY: all test clean FORCE
all: $(PROGRAMS)

# Always ask cargo; it does nothing when the archive is up to date.
$(LIB): FORCE
	cd $(ROOT) && $(CARGO) build --release -p granbed-ffi

$(BUILD):
	mkdir -p $@

$(BUILD)/deposit_c: $(ROOT)/examples/c/deposit.c $(LIB) | $(BUILD)
	$(CC) $(CFLAGS) -I $(INC) $< $(LIB) $(GB_LDFLAGS) -o $@

$(BUILD)/sweep_c: $(ROOT)/examples/c/sweep.c $(LIB) | $(BUILD)
	$(CC) $(CFLAGS) -I $(INC) $< $(LIB) $(GB_LDFLAGS) -o $@

$(BUILD)/deposit_cpp: $(ROOT)/examples/cpp/deposit.cpp $(LIB) | $(BUILD)
	$(CXX) $(CXXFLAGS) -I $(INC) $< $(LIB) $(GB_LDFLAGS) -o $@

$(BUILD)/cd_c: $(ROOT)/examples/c/cd.c $(LIB) | $(BUILD)
	$(CC) $(CFLAGS) -I $(INC) $< $(LIB) $(GB_LDFLAGS) -o $@

$(BUILD)/cd_cpp: $(ROOT)/examples/cpp/cd.cpp $(LIB) | $(BUILD)
	$(CXX) $(CXXFLAGS) -I $(INC) $< $(LIB) $(GB_LDFLAGS) -o $@

$(BUILD)/granbed_mod.o: $(INC)/granbed.f90 | $(BUILD)
	$(FC) $(FFLAGS) -J $(BUILD) -c $< -o $@

$(BUILD)/deposit_f: $(ROOT)/examples/fortran/deposit.f90 $(BUILD)/granbed_mod.o $(LIB)
	$(FC) $(FFLAGS) -I $(BUILD) $< $(BUILD)/granbed_mod.o $(LIB) $(GB_LDFLAGS) -o $@

$(BUILD)/cd_f: $(ROOT)/examples/fortran/cd.f90 $(BUILD)/granbed_mod.o $(LIB)
	$(FC) $(FFLAGS) -I $(BUILD) $< $(BUILD)/granbed_mod.o $(LIB) $(GB_LDFLAGS) -o $@

test: all
	$(BUILD)/deposit_c > $(BUILD)/deposit_c.txt
	$(BUILD)/deposit_cpp > $(BUILD)/deposit_cpp.txt
	$(BUILD)/deposit_f > $(BUILD)/deposit_f.txt
	cmp $(BUILD)/deposit_c.txt $(BUILD)/deposit_cpp.txt
	cmp $(BUILD)/deposit_c.txt $(BUILD)/deposit_f.txt
	cd $(ROOT) && $(CARGO) run -q --release -p granbed-tests --example deposit > $(BUILD)/deposit_rust.txt
	cmp $(BUILD)/deposit_c.txt $(BUILD)/deposit_rust.txt
	$(BUILD)/sweep_c -n 200 -s 1 0 90 45 -o $(BUILD)/sweep.csv
	$(BUILD)/cd_c > $(BUILD)/cd_c.txt
	$(BUILD)/cd_cpp > $(BUILD)/cd_cpp.txt
	$(BUILD)/cd_f > $(BUILD)/cd_f.txt
	cmp $(BUILD)/cd_c.txt $(BUILD)/cd_cpp.txt
	cmp $(BUILD)/cd_c.txt $(BUILD)/cd_f.txt
	cd $(ROOT) && $(CARGO) run -q --release -p granbed-tests --example cd > $(BUILD)/cd_rust.txt
	cmp $(BUILD)/cd_c.txt $(BUILD)/cd_rust.txt
	cat $(BUILD)/deposit_c.txt $(BUILD)/sweep.csv $(BUILD)/cd_c.txt
	@echo "drivers agree: C, C++, Fortran and Rust print the same report (CA and CD)"

clean:
	rm -rf $(BUILD)
