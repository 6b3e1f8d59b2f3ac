# voxproc - one plain Makefile for every program, test and board.
#
#   make            release build of the programs  -> build/host-release/bin/
#   make test       host tests, ASan+UBSan          -> build/host-test/
#   make faults     allocation-failure walks (tests/faults/, minutes)
#   make bench      release benchmarks (printed)
#   make cross      aarch64 release build           -> build/aarch64-linux-gnu-release/bin/
#   make test-aarch64   the same tests cross-built, run under qemu-user
#   make qemu-test  a session on emulated boards (qemu-system-aarch64, board/qemu/)
#   make cross-armhf   armhf (32-bit Pi OS) release  -> build/arm-linux-gnueabihf-release/bin/
#   make test-armhf    the tests cross-built for armhf, run under qemu-arm (UBSan)
#   make install       PREFIX DESTDIR SYSCONFDIR UNITDIR MANDIR; make uninstall; make install-check
#   PI=3|4|5           any build tuned for that Raspberry Pi (docs/deploy.md)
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
# PI=3|4|5: code tuned for that Raspberry Pi's core, in its own build directory
# (build/aarch64-linux-gnu-pi4-release/ ...): -mcpu=cortex-a53 (Pi 3), cortex-a72 (Pi 4),
# cortex-a76 (Pi 5); for armhf also -mfpu=neon-fp-armv8 -mfloat-abi=hard (NEON, hard-float
# ABI). Without PI: the distribution's baseline, aarch64 armv8-a, armhf armv7-a+fp (VFPv3-D16,
# Thumb-2, hard-float), which runs on every Pi from the 2 on. docs/deploy.md.
PI       ?=
PI_CPU_3 := cortex-a53
PI_CPU_4 := cortex-a72
PI_CPU_5 := cortex-a76
PI_CPU   := $(if $(PI),$(or $(PI_CPU_$(PI)),$(error PI=$(PI): use 3, 4 or 5)))
PI_CFLAGS := $(if $(PI_CPU),-mcpu=$(PI_CPU) $(if $(filter arm-%,$(CROSS)),-mfpu=neon-fp-armv8 -mfloat-abi=hard))
ARCH     := $(if $(CROSS),$(patsubst %-,%,$(CROSS)),host)$(if $(PI),-pi$(PI))
BUILD    := build/$(ARCH)-$(VARIANT)

CC       := $(CROSS)gcc
CXX      := $(CROSS)g++
AR       := $(CROSS)ar

WARN     := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes
# 64-bit off_t, ino_t and time_t on 32-bit targets too (armhf): files over 2 GiB, large
# inode numbers and directory offsets (readdir fails with EOVERFLOW otherwise), dates after 2038.
LFS      := -D_FILE_OFFSET_BITS=64 -D_TIME_BITS=64
CFLAGS_BASE := -std=c11 -D_GNU_SOURCE $(LFS) $(WARN) -Ifirmware -I/usr/include/libpng16 -MMD -MP
SAN      := -fsanitize=address,undefined
# armhf tests run under qemu-arm only, whose guest mappings spill into the top GiB of the
# 4 GiB space, past the 3 GiB end of user memory that ASan's 32-bit ARM layout assumes (a
# real ARM kernel's split): thread stacks there stop ASan. UBSan only; ASan runs natively
# and under qemu-aarch64 (docs/deploy.md).
ifeq ($(CROSS),arm-linux-gnueabihf-)
  SAN    := -fsanitize=undefined
endif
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
CFLAGS   += $(CFLAGS_BASE) $(PI_CFLAGS) $(OPT)
LDFLAGS  ?=
LDFLAGS  += $(LDSAN)
LDLIBS   = -lgpiod -lsodium -lgif -ltiff -lpng -lz -lm -lpthread $(DICOM_LIBS)

# Programs: thin main() files; everything else under firmware/ is the library.
PROGRAMS       := voxrender voxphantom voxlink voxfilter voxnode voxroot voxtfg voxcompare
voxnode_MAIN   := firmware/node/voxnode.c
voxrender_MAIN := firmware/root/voxrender.c
voxfilter_MAIN := firmware/root/voxfilter.c
voxroot_MAIN   := firmware/root/voxroot.c
voxtfg_MAIN    := firmware/tfg/voxtfg.c
voxcompare_MAIN := firmware/root/voxcompare.c
voxphantom_MAIN := tools/voxphantom.c
voxlink_MAIN   := tools/voxlink.c
MAINS          := $(foreach p,$(PROGRAMS),$($(p)_MAIN))

# DICOM (firmware/common/dicom_file.h): GDCM when its header and the target's library are
# there (the host, after tools/deps.sh; Debian's libgdcm-dev cannot be installed for arm64
# beside amd64, so a cross build has none), else the backend that says "DICOM: not built".
MULTIARCH := $(shell $(CC) -print-multiarch 2>/dev/null)
GDCM_INC  := /usr/include/gdcm-3.0
HAVE_DICOM := $(if $(and $(wildcard $(GDCM_INC)/gdcmImageReader.h),$(wildcard /usr/lib/$(MULTIARCH)/libgdcmMSFF.so)),1)
DICOM_CXX_SRC := $(if $(HAVE_DICOM),firmware/common/dicom_file_gdcm.cpp)
DICOM_LIBS := $(if $(HAVE_DICOM),-lgdcmMSFF -lgdcmDSED -lgdcmCommon -lstdc++)
# said once per build: by the make that compiles (not the one that recurses into it)
ifeq ($(filter clean deps fuzz% cross cross-armhf test test-aarch64 test-armhf bench qemu-images,$(if $(filter 0,$(MAKELEVEL)),$(MAKECMDGOALS))),)
  $(info DICOM: $(if $(HAVE_DICOM),GDCM,not built (no libgdcm-dev for $(or $(MULTIARCH),this target))))
endif

LIB_SRC  := $(filter-out $(MAINS) $(if $(HAVE_DICOM),firmware/common/dicom_file_none.c),$(wildcard firmware/*/*.c))
# C++ only where a library has no C API (the libcamera grab source, the DICOM reader: C interfaces)
LIB_CXX_SRC := $(wildcard firmware/tfg/*.cpp) $(DICOM_CXX_SRC)
LIB_OBJ  := $(LIB_SRC:%.c=$(BUILD)/%.o) $(LIB_CXX_SRC:%.cpp=$(BUILD)/%.o)
LIB      := $(BUILD)/libvox.a

TEST_SRC := $(wildcard tests/*/test_*.c)
TEST_BIN := $(TEST_SRC:%.c=$(BUILD)/%)
TEST_SUPPORT := $(filter-out $(TEST_SRC),$(wildcard tests/support/*.c))
TEST_SUPPORT_OBJ := $(TEST_SUPPORT:%.c=$(BUILD)/%.o)

BENCH_SRC := $(wildcard tools/bench_*.c)
BENCH_BIN := $(BENCH_SRC:tools/%.c=$(BUILD)/bin/%)

BINS     := $(PROGRAMS:%=$(BUILD)/bin/%)

.PHONY: all programs test test-build faults bench cross test-aarch64 qemu-deps qemu-images qemu-cluster qemu-test install demo deps clean fuzz fuzz-build fuzz-deps fuzz-corpus font chart
.PHONY: cross-armhf test-armhf deps-armhf uninstall install-check
.DEFAULT_GOAL := all

all: programs
programs: $(BINS)

$(BUILD)/%.o: %.c
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -c -o $@ $<

CXXFLAGS := -std=c++17 -D_GNU_SOURCE $(LFS) -Wall -Wextra -Werror -Wshadow -Ifirmware -MMD -MP \
	    $(shell pkg-config --cflags libcamera) $(if $(HAVE_DICOM),-I$(GDCM_INC)) $(PI_CFLAGS) $(OPT)
$(BUILD)/%.o: %.cpp
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) -c -o $@ $<

# what opens grab sources by name (grab_source.c) links the camera library
LIBCAMERA_LIBS := $(shell pkg-config --libs libcamera) -lstdc++
$(BUILD)/bin/voxtfg $(BUILD)/tests/tfg/%: LDLIBS += $(LIBCAMERA_LIBS)

$(LIB): $(LIB_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $^

define program_rule
$(BUILD)/bin/$(1): $(BUILD)/$($(1)_MAIN:%.c=%.o) $(LIB)
	@mkdir -p $$(@D)
	$(CC) $(LDFLAGS) -o $$@ $$^ $$(LDLIBS)
endef
$(foreach p,$(PROGRAMS),$(eval $(call program_rule,$(p))))

$(BUILD)/bin/bench_%: $(BUILD)/tools/bench_%.o $(LIB)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ $(LDLIBS)

$(BUILD)/tests/%.o: CFLAGS += -Itests
# test_dicom checks the backend this build found (GDCM, or the refusal of none)
$(BUILD)/tests/common/test_dicom.o: CFLAGS += -DVOX_HAVE_DICOM=$(if $(HAVE_DICOM),1,0)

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
test: deps $(if $(filter arm-linux-gnueabihf-,$(CROSS)),deps-armhf)
	$(MAKE) --no-print-directory VARIANT=test test-build
	QEMU_RUN="$(QEMU_RUN)" VOX_BIN="build/$(ARCH)-test/bin" \
		tests/run.sh $(patsubst $(BUILD)/%,build/$(ARCH)-test/%,$(TEST_BIN))

test-build: $(TEST_BIN) $(BINS)

# Allocation-failure walks (issue 15 item 6, docs/reliability.md): every
# allocation point of load, link, render, filter and merge on an in-process
# cluster fails in turn.  Minutes of work, so not in `make test`; .ci/run's
# faults stage runs it.
FAULT_BIN := $(patsubst %.c,$(BUILD)/%,$(wildcard tests/faults/*.c))

faults: deps
	$(MAKE) --no-print-directory VARIANT=test $(patsubst $(BUILD)/%,build/$(ARCH)-test/%,$(FAULT_BIN))
	QEMU_RUN="$(QEMU_RUN)" VOX_BIN="build/$(ARCH)-test/bin" \
		tests/run.sh $(patsubst $(BUILD)/%,build/$(ARCH)-test/%,$(FAULT_BIN))

bench:
	$(MAKE) --no-print-directory VARIANT=release $(BENCH_BIN)
	@for b in $(BENCH_BIN); do $(QEMU_RUN) $$b || exit 1; done

cross:
	$(MAKE) --no-print-directory CROSS=aarch64-linux-gnu- VARIANT=release programs

# 32-bit Raspberry Pi OS (armhf): the release programs, and the tests under qemu-arm
# (UBSan only there, see SAN above). tools/deps.sh armhf installs the toolchain and the
# armhf libraries.
cross-armhf: deps-armhf
	$(MAKE) --no-print-directory CROSS=arm-linux-gnueabihf- VARIANT=release programs

test-armhf: deps-armhf
	$(MAKE) --no-print-directory test CROSS=arm-linux-gnueabihf- QEMU_RUN=qemu-arm

deps-armhf:
	@tools/deps.sh armhf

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

# Install (docs/deploy.md): stripped programs ($(CROSS)strip), man pages, systemd
# units and the example cluster file. DESTDIR stages a board image. The units are
# written with the installed paths. $(SYSCONFDIR)/voxproc/cluster.conf is the example
# only where none exists; uninstall removes it only while it is still the example, and
# removes nothing else install did not put there.
PREFIX     ?= /usr/local
BINDIR     ?= $(PREFIX)/bin
SYSCONFDIR ?= /etc
MANDIR     ?= $(PREFIX)/share/man
UNITDIR    ?= $(PREFIX)/lib/systemd/system
UDEVDIR    ?= $(SYSCONFDIR)/udev/rules.d
SYSUSERSDIR ?= $(PREFIX)/lib/sysusers.d
STRIP      := $(CROSS)strip
HAVE_TFG   := $(filter voxtfg,$(PROGRAMS))
MAN1       := voxrender.1 voxfilter.1 voxroot.1
MAN5       := voxproc-cluster.5
MAN8       := voxnode.8 $(if $(HAVE_TFG),voxtfg.8)
UNITS      := voxnode.service voxroot@.service $(if $(HAVE_TFG),voxtfg.service)
ETC        := $(DESTDIR)$(SYSCONFDIR)/voxproc
UNIT_SED   := -e 's|@BINDIR@|$(BINDIR)|g' -e 's|@SYSCONFDIR@|$(SYSCONFDIR)|g'

install: programs
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(MANDIR)/man1 $(DESTDIR)$(MANDIR)/man5 \
		$(DESTDIR)$(MANDIR)/man8 $(DESTDIR)$(UNITDIR) $(DESTDIR)$(UDEVDIR) $(ETC) \
		$(DESTDIR)$(SYSUSERSDIR)
	install -m 755 -s --strip-program=$(STRIP) $(BINS) $(DESTDIR)$(BINDIR)/
	install -m 755 board/rpi/voxproc-uarts $(DESTDIR)$(BINDIR)/
	install -m 644 $(MAN1:%=man/%) $(DESTDIR)$(MANDIR)/man1/
	install -m 644 $(MAN5:%=man/%) $(DESTDIR)$(MANDIR)/man5/
	install -m 644 $(MAN8:%=man/%) $(DESTDIR)$(MANDIR)/man8/
	for u in $(UNITS); do \
		sed $(UNIT_SED) board/rpi/$$u.in >$(DESTDIR)$(UNITDIR)/$$u.tmp && \
		chmod 644 $(DESTDIR)$(UNITDIR)/$$u.tmp && \
		mv $(DESTDIR)$(UNITDIR)/$$u.tmp $(DESTDIR)$(UNITDIR)/$$u || exit 1; \
	done
	install -m 644 board/rpi/60-voxproc-uart.rules $(DESTDIR)$(UDEVDIR)/
	install -m 644 board/rpi/voxproc.sysusers $(DESTDIR)$(SYSUSERSDIR)/voxproc.conf
	install -m 644 board/rpi/cluster.conf $(ETC)/cluster.conf.example
	[ -e $(ETC)/cluster.conf ] || install -m 644 board/rpi/cluster.conf $(ETC)/cluster.conf

uninstall:
	rm -f $(PROGRAMS:%=$(DESTDIR)$(BINDIR)/%) $(DESTDIR)$(BINDIR)/voxproc-uarts
	rm -f $(MAN1:%=$(DESTDIR)$(MANDIR)/man1/%) $(MAN5:%=$(DESTDIR)$(MANDIR)/man5/%) \
		$(MAN8:%=$(DESTDIR)$(MANDIR)/man8/%)
	rm -f $(UNITS:%=$(DESTDIR)$(UNITDIR)/%) $(DESTDIR)$(UDEVDIR)/60-voxproc-uart.rules
	rm -f $(DESTDIR)$(SYSUSERSDIR)/voxproc.conf
	if cmp -s $(ETC)/cluster.conf.example $(ETC)/cluster.conf; then rm -f $(ETC)/cluster.conf; \
	elif [ -e $(ETC)/cluster.conf ]; then echo "uninstall: kept $(ETC)/cluster.conf (edited)"; fi
	rm -f $(ETC)/cluster.conf.example
	[ ! -d $(ETC) ] || rmdir --ignore-fail-on-non-empty $(ETC)

# make install and uninstall into a temporary DESTDIR, checked file by file
# (tools/check_install.sh; CROSS=... checks a cross build's install).
install-check:
	tools/check_install.sh $(if $(CROSS),CROSS=$(CROSS))

demo: deps programs
	tools/demo.sh $(BUILD)/bin out

deps:
	@tools/deps.sh

clean:
	rm -rf build out

# Fuzzing: clang + libFuzzer, ASan and UBSan, with -DVOX_FUZZING (no CRC
# checks, so inputs reach the parsers).  One target for the whole receive
# path, one per payload layout (fuzz_msg.c built per layout), the chunk
# reassembler, COBS, the NRRD reader, the cluster-file parser and the node
# state machine (fuzz_node: message sequences from its parent over a pair link).
# Seeds: tests/fuzz/corpus/<target>/ (committed;
# `make fuzz-corpus` regenerates them with tools/gencorpus.c).
# `make fuzz FUZZ_RUNS=N` runs each target N times (FUZZ_TIME s at most);
# FUZZ_MIN fails the run if fewer executions were done in total.
FUZZ_CC    := clang
FUZZ_SAN   := -fsanitize=address,undefined -fno-sanitize-recover=undefined
FUZZ_CFLAGS := -std=c11 -D_GNU_SOURCE -DVOX_FUZZING -Ifirmware -g -O1 $(FUZZ_SAN) -MMD -MP
FUZZ_LIB_SRC := $(wildcard firmware/link/*.c) firmware/common/args.c \
	firmware/common/alloc.c firmware/common/error.c firmware/common/filter_params.c \
	firmware/common/geometry.c firmware/common/image.c firmware/common/names.c \
	firmware/common/slab.c firmware/common/nrrd.c firmware/common/rawvol.c \
	firmware/common/volume.c firmware/common/infile.c firmware/common/outfile.c \
	firmware/common/cluster.c firmware/common/topology.c firmware/common/grid.c \
	firmware/common/sink.c firmware/common/method.c
FUZZ_OBJ   := $(FUZZ_LIB_SRC:%.c=build/fuzz/obj/%.o)
# the node state machine (fuzz_node) links the whole node library
FUZZ_NODE_SRC := $(sort $(FUZZ_LIB_SRC) $(wildcard firmware/common/*.c) \
	$(filter-out firmware/node/voxnode.c,$(wildcard firmware/node/*.c)))
FUZZ_NODE_OBJ := $(FUZZ_NODE_SRC:%.c=build/fuzz/obj/%.o)
FUZZ_KINDS := hello setup request slice render histreq filter grey image histogram done \
	lines byte box string line lut text lost params spans render_method \
	region region_sums render_eye lines_rgb
FUZZ_TARGETS := frame chunk cobs arq nrrd cluster node $(FUZZ_KINDS:%=msg_%)
FUZZ_BIN   := $(FUZZ_TARGETS:%=build/fuzz/fuzz_%)
FUZZ_RUNS  ?= 60000
FUZZ_TIME  ?= 120
FUZZ_MIN   ?= 0

.SECONDARY: $(FUZZ_NODE_OBJ)

build/fuzz/obj/%.o: %.c
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link -c -o $@ $<

# Static pattern rules, so that make never takes an included .d file for a target.
FUZZ_MSG_BIN := $(FUZZ_KINDS:%=build/fuzz/fuzz_msg_%)
FUZZ_OTHER_BIN := $(filter-out $(FUZZ_MSG_BIN) build/fuzz/fuzz_node,$(FUZZ_BIN))

$(FUZZ_MSG_BIN): build/fuzz/fuzz_msg_%: tests/fuzz/fuzz_msg.c $(FUZZ_OBJ)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -MF $@.d -MT $@ -fsanitize=fuzzer -DFUZZ_KIND='"$*"' -o $@ $< $(FUZZ_OBJ) -lsodium -lz -lm

$(FUZZ_OTHER_BIN): build/fuzz/fuzz_%: tests/fuzz/fuzz_%.c $(FUZZ_OBJ)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -MF $@.d -MT $@ -fsanitize=fuzzer -o $@ $< $(FUZZ_OBJ) -lsodium -lz -lm

build/fuzz/fuzz_node: tests/fuzz/fuzz_node.c $(FUZZ_NODE_OBJ)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -MF $@.d -MT $@ -fsanitize=fuzzer -o $@ $< $(FUZZ_NODE_OBJ) -lgpiod -lsodium -lgif -ltiff -lpng -lz -lm -lpthread

# The volume file readers (docs/data.md): fuzz_reader.c built per reader,
# linked with the readers' own small set (they live in firmware/common).
FUZZ_READERS := tiff nifti pgm
FUZZ_READER_SRC := firmware/common/tiff.c firmware/common/nifti.c firmware/common/pgm.c \
	firmware/common/grid.c firmware/common/rawvol.c firmware/common/sink.c \
	firmware/common/outfile.c firmware/common/volume.c firmware/common/alloc.c \
	firmware/common/error.c firmware/common/lut.c firmware/common/infile.c
FUZZ_READER_OBJ := $(FUZZ_READER_SRC:%.c=build/fuzz/obj/%.o)
FUZZ_READER_BIN := $(FUZZ_READERS:%=build/fuzz/fuzz_reader_%)
FUZZ_TARGETS += $(FUZZ_READERS:%=reader_%)
FUZZ_BIN += $(FUZZ_READER_BIN)

.SECONDARY: $(FUZZ_READER_OBJ)

$(FUZZ_READER_BIN): build/fuzz/fuzz_reader_%: tests/fuzz/fuzz_reader.c $(FUZZ_READER_OBJ)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -MF $@.d -MT $@ -fsanitize=fuzzer -DFUZZ_READER='"$*"' -o $@ $< \
		$(FUZZ_READER_OBJ) -ltiff -lz -lm

# DICOM (fuzz_dicom.c): one file in memory through our layout walk and GDCM, when the
# build has GDCM; its seeds are files pydicom wrote (tests/fuzz/corpus/dicom).
ifneq ($(HAVE_DICOM),)
FUZZ_DICOM_SRC := $(FUZZ_READER_SRC) firmware/common/dicom.c firmware/common/slices.c \
	firmware/common/png.c
FUZZ_DICOM_OBJ := $(FUZZ_DICOM_SRC:%.c=build/fuzz/obj/%.o) build/fuzz/obj/firmware/common/dicom_file_gdcm.o
FUZZ_TARGETS += dicom
FUZZ_BIN += build/fuzz/fuzz_dicom
.SECONDARY: $(FUZZ_DICOM_OBJ)

build/fuzz/obj/%.o: %.cpp
	@mkdir -p $(@D)
	clang++ -std=c++17 -D_GNU_SOURCE -Ifirmware -I$(GDCM_INC) -g -O1 $(FUZZ_SAN) -fno-sanitize=vptr -MMD -MP \
		-fsanitize=fuzzer-no-link -c -o $@ $<

build/fuzz/fuzz_dicom: tests/fuzz/fuzz_dicom.c $(FUZZ_DICOM_OBJ)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -MF $@.d -MT $@ -fsanitize=fuzzer -o $@ $< $(FUZZ_DICOM_OBJ) \
		-lgdcmMSFF -lgdcmDSED -lgdcmCommon -lstdc++ -ltiff -lpng -lz -lm
endif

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

# Speed against accuracy (docs/accuracy.md): tools/sweep.c renders every method over the
# angles, scenes and sizes into the CSV (reference images cached in build/chart-cache, so a
# rerun renders only what changed), tools/chart.py draws the two figures from it
# (python3-matplotlib, tools/deps.sh).  CHART_OPTS=--quick: a few angles, no 256^3/512.
CHART_CSV  := docs/figures/speed-vs-accuracy.csv
CHART_OPTS ?=
chart:
	$(MAKE) --no-print-directory VARIANT=release build/host-release/bin/sweep
	@mkdir -p docs/figures
	build/host-release/bin/sweep $(CHART_CSV) build/chart-cache $(CHART_OPTS)
	/usr/bin/python3 tools/chart.py $(CHART_CSV) docs/figures

$(BUILD)/bin/sweep: $(BUILD)/tools/sweep.o $(LIB)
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
