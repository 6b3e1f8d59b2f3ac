# voxproc - one plain Makefile for every program, test and board.
#
#   make            release build of the programs  -> build/host-release/bin/
#   make test       host tests, ASan+UBSan          -> build/host-test/
#   make bench      release benchmarks (printed)
#   make cross      aarch64 release build           -> build/aarch64-linux-gnu-release/bin/
#   make test CROSS=aarch64-linux-gnu- QEMU_RUN=qemu-aarch64   the same tests, emulated
#   make demo       the main job on the built-in datasets -> out/
#   make deps       install build and test dependencies (idempotent apt-get)
#
# Build directories are per architecture and variant; dependencies come from
# -MMD -MP, never by hand.

CROSS    ?=
QEMU_RUN ?=
VARIANT  ?= release
ARCH     := $(if $(CROSS),$(patsubst %-,%,$(CROSS)),host)
BUILD    := build/$(ARCH)-$(VARIANT)

CC       := $(CROSS)gcc
AR       := $(CROSS)ar

WARN     := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes
CFLAGS_BASE := -std=c11 -D_GNU_SOURCE $(WARN) -Ifirmware -I/usr/include/libpng16 -MMD -MP
SAN      := -fsanitize=address,undefined
ifeq ($(VARIANT),test)
  OPT    := -O1 -g -fno-omit-frame-pointer $(SAN) -fno-sanitize-recover=all
  LDSAN  := $(SAN)
else
  OPT    := -O2 -g
  LDSAN  :=
endif
CFLAGS   ?=
CFLAGS   += $(CFLAGS_BASE) $(OPT)
LDFLAGS  ?=
LDFLAGS  += $(LDSAN)
LDLIBS   := -lpng -lz -lm

# Programs: thin main() files; everything else under firmware/ is the library.
PROGRAMS       := voxrender voxphantom
voxrender_MAIN := firmware/root/voxrender.c
voxphantom_MAIN := tools/voxphantom.c
MAINS          := $(foreach p,$(PROGRAMS),$($(p)_MAIN))

LIB_SRC  := $(filter-out $(MAINS),$(wildcard firmware/*/*.c))
LIB_OBJ  := $(LIB_SRC:%.c=$(BUILD)/%.o)
LIB      := $(BUILD)/libvox.a

TEST_SRC := $(wildcard tests/*/test_*.c)
TEST_BIN := $(TEST_SRC:%.c=$(BUILD)/%)
TEST_SUPPORT := $(filter-out $(TEST_SRC),$(wildcard tests/support/*.c))
TEST_SUPPORT_OBJ := $(TEST_SUPPORT:%.c=$(BUILD)/%.o)

BENCH_SRC := $(wildcard tools/bench_*.c)
BENCH_BIN := $(BENCH_SRC:tools/%.c=$(BUILD)/bin/%)

BINS     := $(PROGRAMS:%=$(BUILD)/bin/%)

.PHONY: all programs test test-build bench cross demo deps clean fuzz
.DEFAULT_GOAL := all

all: programs
programs: $(BINS)

$(BUILD)/%.o: %.c
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -c -o $@ $<

$(LIB): $(LIB_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $^

define program_rule
$(BUILD)/bin/$(1): $(BUILD)/$($(1)_MAIN:%.c=%.o) $(LIB)
	@mkdir -p $$(@D)
	$(CC) $(LDFLAGS) -o $$@ $$^ $(LDLIBS)
endef
$(foreach p,$(PROGRAMS),$(eval $(call program_rule,$(p))))

$(BUILD)/bin/bench_%: $(BUILD)/tools/bench_%.o $(LIB)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ $(LDLIBS)

$(BUILD)/tests/%.o: CFLAGS += -Itests

# The hot loop gains ~30% from -O3 (unrolled 8-voxel blocks); see docs/bench.md.
ifneq ($(VARIANT),test)
$(BUILD)/firmware/node/render.o: CFLAGS += -O3
endif

$(BUILD)/tests/%: $(BUILD)/tests/%.o $(TEST_SUPPORT_OBJ) $(LIB)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ -lcmocka $(LDLIBS)

# Tests always build in the test variant (sanitizers); the programs a test
# starts come from the same build directory.
test: deps
	$(MAKE) --no-print-directory VARIANT=test test-build
	QEMU_RUN="$(QEMU_RUN)" VOX_BIN="build/$(ARCH)-test/bin" \
		tests/run.sh $(patsubst $(BUILD)/%,build/$(ARCH)-test/%,$(TEST_BIN))

test-build: $(TEST_BIN) $(BINS)

bench:
	$(MAKE) --no-print-directory VARIANT=release $(BENCH_BIN)
	@for b in $(BENCH_BIN); do $(QEMU_RUN) $$b || exit 1; done

cross:
	$(MAKE) --no-print-directory CROSS=aarch64-linux-gnu- VARIANT=release programs

demo: deps programs
	tools/demo.sh $(BUILD)/bin out

deps:
	@tools/deps.sh

clean:
	rm -rf build out

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
