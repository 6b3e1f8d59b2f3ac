# voxproc - one plain Makefile for every program, test and board.
#
#   make            release build of the programs  -> build/host-release/bin/
#   make test       host tests, ASan+UBSan          -> build/host-test/
#   make bench      release benchmarks (printed)
#   make cross      aarch64 release build           -> build/aarch64-linux-gnu-release/bin/
#   make test-aarch64   the same tests cross-built, run under qemu-user
#   make qemu-test  a session on emulated boards (qemu-system-aarch64, board/qemu/)
#   make demo       the main job on the built-in datasets -> out/
#   make deps       install build and test dependencies (idempotent apt-get)
#   make VARIANT=tsan test-build   ThreadSanitizer build -> build/host-tsan/ (docs/tsan.md)
#   make fuzz       libFuzzer targets (clang)      -> build/fuzz/, bounded run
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
else ifeq ($(VARIANT),tsan)
  # ThreadSanitizer (docs/tsan.md): make VARIANT=tsan test-build, then run
  # build/host-tsan/tests/node/* and tests/root/test_launch with VOX_BIN=build/host-tsan/bin
  OPT    := -O1 -g -fno-omit-frame-pointer -fsanitize=thread
  LDSAN  := -fsanitize=thread
else
  OPT    := -O2 -g
  LDSAN  :=
endif
CFLAGS   ?=
CFLAGS   += $(CFLAGS_BASE) $(OPT)
LDFLAGS  ?=
LDFLAGS  += $(LDSAN)
LDLIBS   := -lpng -lz -lm -lpthread

# Programs: thin main() files; everything else under firmware/ is the library.
PROGRAMS       := voxrender voxphantom voxlink voxfilter voxnode voxroot voxtfg
voxnode_MAIN   := firmware/node/voxnode.c
voxrender_MAIN := firmware/root/voxrender.c
voxfilter_MAIN := firmware/root/voxfilter.c
voxroot_MAIN   := firmware/root/voxroot.c
voxtfg_MAIN    := firmware/tfg/voxtfg.c
voxphantom_MAIN := tools/voxphantom.c
voxlink_MAIN   := tools/voxlink.c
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

.PHONY: all programs test test-build bench cross test-aarch64 qemu-deps qemu-images qemu-cluster qemu-test install demo deps clean fuzz fuzz-build fuzz-deps fuzz-corpus font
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

# Hot loops: render.c gains ~30% from -O3 (unrolled 8-voxel blocks), image.c's
# merge loops are vectorised only at -O3; see docs/bench.md.
ifneq ($(VARIANT),test)
$(BUILD)/firmware/node/render.o $(BUILD)/firmware/common/image.o: CFLAGS += -O3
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

# Emulated boards (board/qemu/, docs/qemu.md).  test-aarch64: the tests
# cross-built for the Pi and run under qemu-user.  qemu-images: the aarch64
# programs (make cross; their shared libraries go into the boards' images)
# and Debian's arm64 kernels and busybox (apt-get download, cached in
# build/qemu/cache).  qemu-cluster: qemu-system-aarch64 boards (3 nodes x 2
# cores and a root, LINK=tcp|uart) with the root board's menu console on this
# terminal.  qemu-test: the scripted session on them, UART and TCP, equal to
# the host's single-process results, footprint and fault drill.
QEMU_CACHE := build/qemu/cache
LINK       ?= tcp

test-aarch64:
	$(MAKE) --no-print-directory test CROSS=aarch64-linux-gnu- QEMU_RUN=qemu-aarch64

qemu-deps:
	@tools/deps.sh qemu

qemu-images: qemu-deps
	$(MAKE) --no-print-directory cross
	board/qemu/fetch.sh $(QEMU_CACHE) cloud generic

qemu-cluster: qemu-images
	/usr/bin/python3 board/qemu/cluster.py --link $(LINK)

qemu-test: qemu-images
	$(MAKE) --no-print-directory VARIANT=release programs
	/usr/bin/python3 board/qemu/test.py build/host-release/bin

# Install the programs (PREFIX=/usr/local; DESTDIR for staging a board image).
PREFIX  ?= /usr/local
install: programs
	install -d $(DESTDIR)$(PREFIX)/bin
	install -m 755 $(BINS) $(DESTDIR)$(PREFIX)/bin/

demo: deps programs
	tools/demo.sh $(BUILD)/bin out

deps:
	@tools/deps.sh

clean:
	rm -rf build out

# Fuzzing: clang + libFuzzer, ASan and UBSan, with -DVOX_FUZZING (no CRC
# checks, so inputs reach the parsers).  One target for the whole receive
# path, one per payload layout (fuzz_msg.c built per layout), the chunk
# reassembler and COBS.  Seeds: tests/fuzz/corpus/<target>/ (committed;
# `make fuzz-corpus` regenerates them with tools/gencorpus.c).
# `make fuzz FUZZ_RUNS=N` runs each target N times (FUZZ_TIME s at most);
# FUZZ_MIN fails the run if fewer executions were done in total.
FUZZ_CC    := clang
FUZZ_SAN   := -fsanitize=address,undefined -fno-sanitize-recover=undefined
FUZZ_CFLAGS := -std=c11 -D_GNU_SOURCE -DVOX_FUZZING -Ifirmware -g -O1 $(FUZZ_SAN) -MMD -MP
FUZZ_LIB_SRC := $(wildcard firmware/link/*.c) firmware/common/args.c \
	firmware/common/alloc.c firmware/common/error.c firmware/common/filter_params.c \
	firmware/common/geometry.c firmware/common/image.c firmware/common/names.c \
	firmware/common/slab.c
FUZZ_OBJ   := $(FUZZ_LIB_SRC:%.c=build/fuzz/obj/%.o)
FUZZ_KINDS := hello setup request slice render histreq filter grey image histogram done \
	lines byte box string line lut text lost params
FUZZ_TARGETS := frame chunk cobs $(FUZZ_KINDS:%=msg_%)
FUZZ_BIN   := $(FUZZ_TARGETS:%=build/fuzz/fuzz_%)
FUZZ_RUNS  ?= 60000
FUZZ_TIME  ?= 120
FUZZ_MIN   ?= 0

.SECONDARY: $(FUZZ_OBJ)

build/fuzz/obj/%.o: %.c
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link -c -o $@ $<

# Static pattern rules, so that make never takes an included .d file for a target.
FUZZ_MSG_BIN := $(FUZZ_KINDS:%=build/fuzz/fuzz_msg_%)
FUZZ_OTHER_BIN := $(filter-out $(FUZZ_MSG_BIN),$(FUZZ_BIN))

$(FUZZ_MSG_BIN): build/fuzz/fuzz_msg_%: tests/fuzz/fuzz_msg.c $(FUZZ_OBJ)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -MF $@.d -MT $@ -fsanitize=fuzzer -DFUZZ_KIND='"$*"' -o $@ $< $(FUZZ_OBJ) -lz -lm

$(FUZZ_OTHER_BIN): build/fuzz/fuzz_%: tests/fuzz/fuzz_%.c $(FUZZ_OBJ)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -MF $@.d -MT $@ -fsanitize=fuzzer -o $@ $< $(FUZZ_OBJ) -lz -lm

fuzz-deps:
	@tools/deps.sh fuzz

fuzz-build: $(FUZZ_BIN)

fuzz: fuzz-deps
	$(MAKE) --no-print-directory fuzz-build
	FUZZ_TIME=$(FUZZ_TIME) FUZZ_MIN=$(FUZZ_MIN) tools/fuzz.sh $(FUZZ_RUNS) $(FUZZ_TARGETS)

fuzz-corpus: $(BUILD)/bin/gencorpus
	rm -rf tests/fuzz/corpus
	$(BUILD)/bin/gencorpus tests/fuzz/corpus

$(BUILD)/bin/gencorpus: $(BUILD)/tools/gencorpus.o $(LIB)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ $(LDLIBS)

# The display's built-in font (firmware/tfg/font_builtin.h, committed) from
# console-setup-linux's Lat15-VGA16; see tools/genfont.c.
font: $(BUILD)/bin/genfont
	$(BUILD)/bin/genfont > firmware/tfg/font_builtin.h.tmp
	mv firmware/tfg/font_builtin.h.tmp firmware/tfg/font_builtin.h

$(BUILD)/bin/genfont: $(BUILD)/tools/genfont.o $(LIB)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ $(LDLIBS)

-include $(shell find $(BUILD) build/fuzz -name '*.d' 2>/dev/null)
