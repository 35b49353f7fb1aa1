# HyQ reflex-locomotion controller -- top-level build.
#
#   make sim        install what is missing, build ./hyq_ctrl, ./hyq_sim, ./hyq_elm
#   make test       every test (CMocka, sanitizers, fuzz replay, simulator, pytest, HIL)
#   make bench      benchmarks, figures into build/bench.json
#   make clean      build outputs (keeps build/cache: pip's wheels, the VM kernel)
#   make distclean  also .venv and the caches
#   make lock       re-resolve requirements.txt into requirements-lock.txt
#
# Sources are picked up by wildcard; a directory with special needs adds a
# fragment named <dir>/*.mk (included below) instead of editing this file.

# Every recipe line stops at the first failing command, pipelines included.
SHELL       := /bin/bash
.SHELLFLAGS := -eo pipefail -c
BUILD    := build
GEN      := $(BUILD)/gen
VENV     := .venv
PY       := $(VENV)/bin/python
URDF     := sim_bridge/model/hyq.urdf

# Everything the build and the tests write stays under build/ (scratch files,
# caches, matplotlib's and dask's state, bytecode): nothing in /tmp or $$HOME.
# Fixed to the top build/ so that sub-makes with BUILD=build/san share them.
SCRATCH  := $(CURDIR)/build/tmp
CACHE    := $(CURDIR)/build/cache
export TMPDIR                   := $(SCRATCH)
export XDG_CACHE_HOME           := $(CACHE)
export MPLCONFIGDIR             := $(CACHE)/matplotlib
export DASK_TEMPORARY_DIRECTORY := $(SCRATCH)/dask
export PYTHONPYCACHEPREFIX      := $(CURDIR)/build/pycache
export PIP_CACHE_DIR            := $(CACHE)/pip
$(shell mkdir -p $(SCRATCH) $(CACHE)/matplotlib)

CC       ?= gcc
CXX      ?= g++
OPT      ?= -O2
WARN     := -Wall -Wextra -Werror
INC      := -Ifirmware -I$(GEN) -Ihal -Isim_bridge -I$(GEN)/lcm -Itools/common
# firmware/: C11, float32, no heap, no OS.
FW_CFLAGS  := -std=c11 $(WARN) -Wstrict-prototypes -Wshadow -Wdouble-promotion $(OPT) -g $(INC)
# host code (hal/, tools/*.c, tests): C11 with POSIX.
HOST_CFLAGS := -std=c11 -D_DEFAULT_SOURCE $(WARN) $(OPT) -g $(INC)
CXXFLAGS := -std=c++17 $(WARN) $(OPT) -g $(INC) -I/usr/include/eigen3
SIM_LIBS := -lode -lurdfdom_model -lconsole_bridge -lstdc++ -lm
LCM_LIBS := -llcm
LDFLAGS  ?=

.PHONY: all sim deps test-deps venv lock test test-c test-py bench clean distclean help
all: sim

help:
	@sed -n '2,11p' Makefile

# ---------------------------------------------------------------- setup
# Debian packages (tools/setup_deps.sh: as root it installs them, otherwise it
# names the one apt-get command for root) and ./.venv (tools/make_venv.sh:
# requirements.txt at the versions of requirements-lock.txt; a broken or
# half-made venv is made again).
$(BUILD)/.deps-ok: tools/setup_deps.sh
	@mkdir -p $(BUILD)
	@tools/setup_deps.sh sim
	@touch $@
deps: $(BUILD)/.deps-ok
# What make test needs beyond the build, in one apt-get run.
$(BUILD)/.test-deps-ok: tools/setup_deps.sh
	@mkdir -p $(BUILD)
	@tools/setup_deps.sh sim test arm hil
	@touch $@
test-deps: $(BUILD)/.test-deps-ok

# Then hyqtools.pth: it puts the project's Python package (tools/hyqtools, run
# as `.venv/bin/python -m hyqtools.NAME`) and the LCM types generated from
# hal/lcmtypes/ (build/gen/lcm/py) on the venv's path, so no tool or test
# edits sys.path.
VENV_PTH = printf '%s\n' "$(CURDIR)/tools" "$(CURDIR)/$(GEN)/lcm/py" \
           > "$$($(PY) -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/hyqtools.pth"
$(VENV)/.ok: requirements.txt requirements-lock.txt tools/make_venv.sh | $(BUILD)/.deps-ok
	@tools/make_venv.sh $(VENV)
	@$(VENV_PTH)
# Checked on every make (a fraction of a second): repairs a venv broken since.
venv: | $(BUILD)/.deps-ok
	@tools/make_venv.sh $(VENV)
	@$(VENV_PTH)
lock: | $(BUILD)/.deps-ok
	@tools/make_venv.sh --lock
	@tools/make_venv.sh $(VENV)

# ---------------------------------------------------------------- generated code
$(GEN)/hyq_robot_params.h: $(URDF) tools/hyqtools/gen_robot_params.py
	@mkdir -p $(GEN)
	python3 tools/hyqtools/gen_robot_params.py $(URDF) $@

LCM_TYPES := $(wildcard hal/lcmtypes/*.lcm)
$(GEN)/lcm/.ok: $(LCM_TYPES) tools/hyqtools/lcm_schema.py $(BUILD)/.deps-ok
	@rm -rf $(GEN)/lcm && mkdir -p $(GEN)/lcm/py
	lcm-gen -c --c-cpath $(GEN)/lcm --c-hpath $(GEN)/lcm $(LCM_TYPES)
	lcm-gen -p --ppath $(GEN)/lcm/py $(LCM_TYPES)
	python3 tools/hyqtools/lcm_schema.py hal/lcmtypes/hyq_tick_t.lcm $(GEN)/lcm/hyq_tick_record.h
	@touch $@
LCM_C_SRCS = $(wildcard $(GEN)/lcm/*.c)

GENERATED := $(GEN)/hyq_robot_params.h $(GEN)/lcm/.ok

# ---------------------------------------------------------------- firmware
FW_SRCS := $(wildcard firmware/*.c)
FW_OBJS := $(patsubst %.c,$(BUILD)/%.o,$(FW_SRCS))
$(BUILD)/firmware/%.o: firmware/%.c $(GENERATED) $(wildcard firmware/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(FW_CFLAGS) -c $< -o $@
$(BUILD)/libhyqfw.a: $(FW_OBJS)
	@rm -f $@
	ar rcs $@ $^
	@# The firmware must not reach the heap: no object may reference it.
	@if nm $@ | grep -E ' U (malloc|calloc|realloc|free|aligned_alloc|posix_memalign)$$'; then \
	    echo "error: firmware references the heap" >&2; rm -f $@; exit 1; fi

# ---------------------------------------------------------------- simulator
SIM_SRCS := $(wildcard sim_bridge/*.cpp sim_bridge/*.c)
SIM_OBJS := $(patsubst %,$(BUILD)/%.o,$(basename $(SIM_SRCS)))
$(BUILD)/sim_bridge/%.o: sim_bridge/%.cpp $(GENERATED) $(wildcard sim_bridge/*.h sim_bridge/*.hpp)
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) -c $< -o $@
$(BUILD)/sim_bridge/%.o: sim_bridge/%.c $(GENERATED) $(wildcard sim_bridge/*.h hal/hal.h firmware/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -c $< -o $@
$(BUILD)/libhyqsim.a: $(SIM_OBJS)
	@rm -f $@
	ar rcs $@ $^

# ---------------------------------------------------------------- HAL + host programs
HAL_SRCS  := $(wildcard hal/*.c)
HOST_SRCS := $(wildcard tools/hyq_ctrl/*.c tools/common/*.c)
HAL_OBJS  := $(patsubst %.c,$(BUILD)/%.o,$(HAL_SRCS))
HOST_OBJS := $(patsubst %.c,$(BUILD)/%.o,$(HOST_SRCS))
$(BUILD)/hal/%.o: hal/%.c $(GENERATED) $(wildcard hal/*.h tools/common/*.h firmware/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -c $< -o $@
$(BUILD)/tools/common/%.o: tools/common/%.c $(wildcard tools/common/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -c $< -o $@
$(BUILD)/tools/hyq_ctrl/%.o: tools/hyq_ctrl/%.c $(GENERATED) $(wildcard tools/hyq_ctrl/*.h tools/common/*.h hal/*.h firmware/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -c $< -o $@
$(BUILD)/lcm/%.o: $(GEN)/lcm/%.c $(GEN)/lcm/.ok
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -Wno-unused-parameter -c $< -o $@
LCM_OBJS = $(patsubst $(GEN)/lcm/%.c,$(BUILD)/lcm/%.o,$(LCM_C_SRCS))

hyq_ctrl: $(GENERATED) $(HOST_OBJS) $(HAL_OBJS) $(BUILD)/libhyqfw.a $(BUILD)/libhyqsim.a
	$(MAKE) --no-print-directory $(LCM_OBJS)
	$(CXX) $(LDFLAGS) -o $@ $(HOST_OBJS) $(HAL_OBJS) $(LCM_OBJS) $(BUILD)/libhyqfw.a $(BUILD)/libhyqsim.a $(SIM_LIBS) $(LCM_LIBS) -lm

PROGRAMS := hyq_ctrl
# Inside make test's group run (TEST_GROUP_RUN=1) the parent has made sim:
# then it is a no-op, so that no group waits for it (make -j starts the groups
# in the order of TEST_GROUPS only if none has a prerequisite still to make).
ifeq ($(TEST_GROUP_RUN),1)
sim: ;
else
sim: deps venv $(GENERATED)
	@$(MAKE) --no-print-directory $(PROGRAMS)
endif

# ---------------------------------------------------------------- tests
# test/c/test_*.c: CMocka unit tests of the firmware (fake clock, fake sensors).
C_TESTS := $(patsubst test/c/%.c,$(BUILD)/test/%,$(wildcard test/c/test_*.c))
$(BUILD)/test/%: test/c/%.c $(BUILD)/libhyqfw.a $(wildcard test/c/*.h firmware/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -Itest/c $< -o $@ $(BUILD)/libhyqfw.a -lcmocka -lm
# test/sim/test_*.c: CMocka tests of the simulator through its C API.
SIM_TESTS := $(patsubst test/sim/%.c,$(BUILD)/test/sim/%,$(wildcard test/sim/test_*.c))
$(BUILD)/test/sim/%: test/sim/%.c $(BUILD)/libhyqsim.a $(BUILD)/libhyqfw.a $(wildcard test/sim/*.h sim_bridge/*.h)
	@mkdir -p $(dir $@)
	$(CXX) -x c -std=c11 -D_DEFAULT_SOURCE $(WARN) $(OPT) $(INC) -c $< -o $@.o
	$(CXX) $(LDFLAGS) $@.o -o $@ $(BUILD)/libhyqsim.a $(BUILD)/libhyqfw.a $(SIM_LIBS) -lcmocka

# Fragments add to these.
EXTRA_TESTS :=
TEST_RUNS   :=
BENCH_RUNS  :=
-include $(wildcard firmware/*.mk sim_bridge/*.mk hal/*.mk tools/*.mk tools/*/*.mk test/*/*.mk)

test-c: sim $(C_TESTS) $(SIM_TESTS) $(EXTRA_TESTS)
	@for t in $(C_TESTS) $(SIM_TESTS) $(TEST_RUNS); do \
	    echo "== $$t"; HYQ_URDF=$(URDF) $$t; done

# The firmware and simulator unit tests again, built with AddressSanitizer and
# UndefinedBehaviorSanitizer (clang), in build/san.  Any report fails the run.
SAN_FLAGS := -O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
.PHONY: test-san run-san-tests
test-san: test-deps
	$(MAKE) --no-print-directory BUILD=$(BUILD)/san CC=clang-14 CXX=clang++-14 \
	    OPT="$(SAN_FLAGS)" LDFLAGS="$(SAN_FLAGS)" run-san-tests
# test_rls_long (10^6 float64-checked updates) repeats test_rls's code paths for
# numerics; under the sanitizers it would only add minutes.
SAN_TESTS = $(filter-out %/test_rls_long,$(C_TESTS)) $(SIM_TESTS)
run-san-tests: $(SAN_TESTS)
	@for t in $(SAN_TESTS); do \
	    echo "== [asan+ubsan] $$t"; HYQ_URDF=$(URDF) ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
	    UBSAN_OPTIONS=print_stacktrace=1 $$t; done

# pytest: its temporary directories in build/pytest (emptied at each start;
# pytest.ini puts its cache in build/ too).  kin_dump is the firmware side of
# test_kinematics_urdf.py.
test-py: sim $(BUILD)/test/kin_dump
	$(PY) -m pytest -q --basetemp=$(BUILD)/pytest test/py

# make test: the set-up, then the test groups two at a time, each to the end
# (-k) so one run shows every failure; any failure fails make test.  The two
# long single-process groups start first, side by side: the HIL run (a VM on
# about one core) and pytest; the builds and C tests fill the slots they leave.
TEST_GROUPS := hil test-py test-c test-san fuzz-smoke
test: sim test-deps
	@t0=$$(date +%s); rc=0; \
	$(MAKE) --no-print-directory -k -j2 TEST_GROUP_RUN=1 $(TEST_GROUPS) || rc=$$?; \
	dt=$$(( $$(date +%s) - t0 )); \
	if [ $$rc = 0 ]; then echo "make test: all passed ($(TEST_GROUPS)) in $$((dt / 60)) min $$((dt % 60)) s"; \
	else echo "make test: FAILED (see the errors above; groups: $(TEST_GROUPS)) after $$((dt / 60)) min $$((dt % 60)) s" >&2; exit 1; fi

# Each benchmark writes one JSON object into build/bench/; they are merged.
bench: sim $(BENCH_RUNS)
	@python3 tools/hyqtools/merge_json.py $(BUILD)/bench.json $(BUILD)/bench/*.json

# clean: what the build made; build/cache (pip's wheels, the VM's kernel and
# initramfs) stays, so the next make sim / make hil need not download again.
# distclean: also the venv, the caches and bytecode left by tools run by hand.
clean:
	@if [ -d $(BUILD) ]; then find $(BUILD) -mindepth 1 -maxdepth 1 ! -name cache -exec rm -rf {} +; fi
	rm -f $(PROGRAMS)
distclean: clean
	rm -rf $(BUILD) $(VENV) .pytest_cache
	find . -path ./.git -prune -o -name __pycache__ -type d -prune -exec rm -rf {} +
