# fragzone -- build, test, lint, bench.
#   make            library (lib/libfragzone.a) and program (bin/fragzone)
#   make test       build and run every Criterion test (the README's test command)
#   make test SAN=1 the same under AddressSanitizer + UBSan (separate build tree)
#   make lint       clang-format check and cppcheck
#   make bench      benchmarks (figures on stdout)
#   make demo       the paper's elevation sweep, plotted (see README)
#   make deps       install missing Debian packages (scripts/install-deps.sh)

CC      ?= cc
ifeq ($(CC),cc)
CC      := gcc
endif
PKGS    := hdf5-serial libconfig
PKG_CFLAGS := $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
PKG_LIBS   := $(shell pkg-config --libs $(PKGS) 2>/dev/null) -lhdf5_hl
SUN_LIBS   := -lsundials_cvode -lsundials_nvecserial -lsundials_sunnonlinsolfixedpoint

OPT     ?= -O2
CFLAGS  := -std=c11 $(OPT) -g -fno-math-errno -Wall -Wextra -pedantic -Werror -D_DEFAULT_SOURCE -fopenmp \
           -Iinclude -Isrc $(PKG_CFLAGS)
LDLIBS  := $(PKG_LIBS) $(SUN_LIBS) -lm
LDFLAGS := -fopenmp

ifeq ($(SAN),1)
BUILD   := build/san
CFLAGS  += -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
LDFLAGS += -fsanitize=address,undefined
else
BUILD   := build/rel
endif

LIB_SRC := $(filter-out src/main.c,$(wildcard src/*.c))
LIB_OBJ := $(patsubst src/%.c,$(BUILD)/src/%.o,$(LIB_SRC))
LIB     := $(BUILD)/libfragzone.a
TEST_SRC := $(wildcard tests/*.c)
TEST_OBJ := $(patsubst tests/%.c,$(BUILD)/tests/%.o,$(TEST_SRC))
TEST_BIN := $(BUILD)/test_fragzone
BENCH_SRC := $(wildcard bench/*.c)
BENCH_BIN := $(patsubst bench/%.c,$(BUILD)/bench/%,$(BENCH_SRC))

ifeq ($(SAN),1)
PROG    := $(BUILD)/fragzone
else
PROG    := bin/fragzone
endif

.PHONY: all test lint format bench demo deps clean check-symbols

all: $(LIB) $(PROG)
	@mkdir -p lib && cp $(LIB) lib/libfragzone.a

$(BUILD)/src/%.o: src/%.c $(wildcard include/*.h) $(wildcard src/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/tests/%.o: tests/%.c $(wildcard include/*.h) $(wildcard src/*.h tests/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(shell pkg-config --cflags criterion) -c $< -o $@

$(BUILD)/bench/%: bench/%.c $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $< -o $@ $(LDFLAGS) $(LIB) $(LDLIBS)

$(LIB): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

$(PROG): $(BUILD)/src/main.o $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $< -o $@ $(LDFLAGS) $(LIB) $(LDLIBS)

$(TEST_BIN): $(TEST_OBJ) $(LIB)
	$(CC) $(TEST_OBJ) -o $@ $(LDFLAGS) $(LIB) $(LDLIBS) $(shell pkg-config --libs criterion)

# Tests find the program and the data through these variables.
test: $(PROG) $(TEST_BIN)
	FZ_PROG=$(abspath $(PROG)) FZ_ROOT=$(CURDIR) $(TEST_BIN) --jobs 2 $(TESTFLAGS)

check-symbols: $(LIB)
	@bad=$$(nm -g --defined-only $(LIB) | awk 'NF==3 && $$2 ~ /[TDBR]/ {print $$3}' | grep -v '^fz_' || true); \
	if [ -n "$$bad" ]; then echo "exported symbols without the fz_ prefix:"; echo "$$bad"; exit 1; fi; \
	echo "check-symbols: every exported symbol carries fz_"

FMT_FILES := $(wildcard include/*.h src/*.c src/*.h tests/*.c tests/*.h bench/*.c)
lint: check-symbols
	clang-format --dry-run -Werror $(FMT_FILES)
	cppcheck --quiet --error-exitcode=1 --enable=warning,performance,portability \
	  --inline-suppr --std=c11 -D_DEFAULT_SOURCE -Iinclude -Isrc src include

format:
	clang-format -i $(FMT_FILES)

bench: $(BENCH_BIN) $(PROG)
	@for b in $(BENCH_BIN); do echo "== $$b"; FZ_PROG=$(abspath $(PROG)) FZ_ROOT=$(CURDIR) $$b || exit 1; done

demo: $(PROG)
	mkdir -p out
	$(PROG) sweep configs/paper-elevation-sweep.cfg -o out/elevation.h5
	$(PROG) sweep configs/paper-speed-sweep.cfg -o out/speed.h5
	/usr/bin/python3 scripts/plot_trajectory.py out/elevation.h5 --speed out/speed.h5 -o out/

deps:
	bash scripts/install-deps.sh

clean:
	rm -rf build bin lib out
