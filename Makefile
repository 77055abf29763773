# libshellfrag: non-recursive, out-of-tree build (STYLE.md C12).
#   make [B=build]        library (.so, .a), pkg-config file, examples
#   make check            every test: Check suites, export/header checks, Python unittest
#   make check-c          the C part only (used for the sanitizer build: make check-c SANITIZE=1)
#   make check-valgrind   the Check suites under valgrind (no leaks, no errors)
#   make demo             the main job on the embedded default
#   make bench            benchmarks against the peers (ratios, not timed tests)
#   make deps             install the Debian packages everything needs (idempotent)
#   make install PREFIX=/usr/local DESTDIR=   /  make uninstall
#   make abi-check / abi-dump, make docs, make clean
# Sources are picked up by wildcard: libshellfrag/*.c (library), tests/test_*.c (one
# Check suite each), examples/*.c (one driver each, named after the file), bench/*.c.

B          ?= build
PREFIX     ?= /usr/local
LIBDIR     ?= $(PREFIX)/lib
INCLUDEDIR ?= $(PREFIX)/include
BINDIR     ?= $(PREFIX)/bin
PCDIR      ?= $(LIBDIR)/pkgconfig
PYDIR      ?= $(PREFIX)/lib/python3/dist-packages
DESTDIR    ?=
CC         ?= cc
CFLAGS     ?= -O2 -g
PYTHON     ?= /usr/bin/python3

VER_FILE  = include/shellfrag/sf_common.h
VMAJOR   := $(shell sed -n 's/^\#define SF_VERSION_MAJOR \([0-9]*\).*/\1/p' $(VER_FILE))
VMINOR   := $(shell sed -n 's/^\#define SF_VERSION_MINOR \([0-9]*\).*/\1/p' $(VER_FILE))
VPATCH   := $(shell sed -n 's/^\#define SF_VERSION_PATCH \([0-9]*\).*/\1/p' $(VER_FILE))
VERSION   = $(VMAJOR).$(VMINOR).$(VPATCH)
# 0.x: any minor may break, so the soname carries the minor (STYLE.md C11).
SOVERSION = $(if $(filter 0,$(VMAJOR)),$(VMAJOR).$(VMINOR),$(VMAJOR))

DEP_PKGS  = gsl qhull_r libpng
DEP_CFLAGS := $(shell pkg-config --cflags $(DEP_PKGS) 2>/dev/null)
DEP_LIBS   := $(shell pkg-config --libs $(DEP_PKGS) 2>/dev/null) -lm
CHECK_CFLAGS := $(shell pkg-config --cflags check 2>/dev/null)
CHECK_LIBS   := $(shell pkg-config --libs check 2>/dev/null)

ifeq ($(SANITIZE),1)
SAN_FLAGS = -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
endif

# -ffp-contract=off: no fused multiply-add, so results are the same bit for bit on every
# CPU; -fno-math-errno: sqrt needs no errno branch (its result is correctly rounded either
# way, so numbers do not change) and can be vectorised.
WARN      = -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes
SF_CFLAGS = -std=c11 $(WARN) -fPIC -fvisibility=hidden -ffp-contract=off -fno-math-errno -fopenmp \
            -DSF_BUILDING -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -Iinclude -Ilibshellfrag \
            $(DEP_CFLAGS) $(SAN_FLAGS)
SO_LDFLAGS = -shared -Wl,-soname,libshellfrag.so.$(SOVERSION) \
             -Wl,--version-script,libshellfrag/shellfrag.map -Wl,--no-undefined -fopenmp
# MPI=1 builds the example drivers with mpicc and -DSF_USE_MPI (sf-sweep across machines);
# use a build folder of its own, e.g. make MPI=1 B=build-mpi.
EXCC = $(CC)
ifeq ($(MPI),1)
EXCC = mpicc
MPI_FLAGS = -DSF_USE_MPI
endif
# Programs use public headers only and link the build tree's .so through a relative rpath.
APP_CFLAGS = -std=c11 $(WARN) -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -Iinclude $(SAN_FLAGS) $(MPI_FLAGS)
APP_LIBS   = -L$(B)/lib -lshellfrag -Wl,-rpath,'$$ORIGIN/../lib' -lm $(SAN_FLAGS)

SRC      = $(sort $(wildcard libshellfrag/*.c))
OBJ      = $(SRC:libshellfrag/%.c=$(B)/obj/%.o)
HDRS     = $(wildcard include/*.h include/shellfrag/*.h)
PRIV_HDRS = $(wildcard libshellfrag/*.h)
SO_REAL  = $(B)/lib/libshellfrag.so.$(VERSION)
SO_LINKS = $(B)/lib/libshellfrag.so.$(SOVERSION) $(B)/lib/libshellfrag.so
STATIC   = $(B)/lib/libshellfrag.a
PCFILE   = $(B)/shellfrag.pc

EX_SRC   = $(sort $(wildcard examples/*.c))
EX_BIN   = $(EX_SRC:examples/%.c=$(B)/bin/%)
TEST_SRC = $(sort $(wildcard tests/test_*.c))
TEST_HELPERS = $(filter-out tests/check_main.c $(TEST_SRC) tests/layout_dump.c tests/fuzz_%.c tests/internal_%.c,$(wildcard tests/*.c))
TEST_BIN = $(B)/tests/check_shellfrag
# internals (no public API reaches them), linked against the static library
INTERNAL_BIN = $(B)/tests/check_internal
BENCH_SRC = $(sort $(wildcard bench/*.c))
BENCH_BIN = $(BENCH_SRC:bench/%.c=$(B)/bench/%)

.PHONY: all lib examples check check-c check-exports check-headers check-python \
        check-valgrind demo bench deps install uninstall abi-dump abi-check docs clean \
        figures reproduce $(PCFILE)

all: lib examples

lib: $(SO_REAL) $(SO_LINKS) $(STATIC) $(PCFILE)

$(B)/obj $(B)/lib $(B)/bin $(B)/tests $(B)/bench:
	mkdir -p $@

$(B)/obj/%.o: libshellfrag/%.c $(HDRS) $(PRIV_HDRS) | $(B)/obj
	$(CC) $(SF_CFLAGS) $(CFLAGS) -c $< -o $@

$(SO_REAL): $(OBJ) libshellfrag/shellfrag.map | $(B)/lib
	$(CC) $(CFLAGS) $(SAN_FLAGS) $(SO_LDFLAGS) $(LDFLAGS) $(OBJ) $(DEP_LIBS) -o $@

$(SO_LINKS) &: $(SO_REAL)
	ln -sf libshellfrag.so.$(VERSION) $(B)/lib/libshellfrag.so.$(SOVERSION)
	ln -sf libshellfrag.so.$(SOVERSION) $(B)/lib/libshellfrag.so

$(STATIC): $(OBJ) | $(B)/lib
	rm -f $@
	ar rcs $@ $(OBJ)

# Regenerated on every run: PREFIX may differ (zstd's fix).
$(PCFILE): pkgconfig/shellfrag.pc.in
	@mkdir -p $(B)
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@LIBDIR@|$(LIBDIR)|' -e 's|@INCLUDEDIR@|$(INCLUDEDIR)|' \
	    -e 's|@VERSION@|$(VERSION)|' $< > $@

examples: $(EX_BIN)

$(B)/bin/%: examples/%.c $(HDRS) $(wildcard examples/*.h) $(SO_LINKS) | $(B)/bin
	$(EXCC) $(APP_CFLAGS) $(CFLAGS) $< -o $@ $(APP_LIBS)

# ---- tests -------------------------------------------------------------------------
# One Check suite per tests/test_<name>.c, defining Suite *sf_<name>_suite(void); the
# runner's list is generated from the file names.
$(B)/tests/sf_suites.inc: $(TEST_SRC) | $(B)/tests
	for f in $(TEST_SRC); do n=$${f#tests/test_}; echo "SF_SUITE($${n%.c})"; done > $@

$(TEST_BIN): tests/check_main.c $(TEST_SRC) $(TEST_HELPERS) $(wildcard tests/*.h) $(B)/tests/sf_suites.inc $(HDRS) $(SO_LINKS)
	$(CC) $(APP_CFLAGS) $(CHECK_CFLAGS) $(CFLAGS) -I$(B)/tests -Itests \
	    -DSF_TEST_DATA_DIR='"tests/data"' tests/check_main.c $(TEST_SRC) $(TEST_HELPERS) -o $@ \
	    -L$(B)/lib -lshellfrag -Wl,-rpath,'$$ORIGIN/../lib' $(CHECK_LIBS) -lm $(SAN_FLAGS)

$(INTERNAL_BIN): tests/internal_check.c $(STATIC) $(HDRS) $(PRIV_HDRS) | $(B)/tests
	$(CC) $(APP_CFLAGS) -Ilibshellfrag -fopenmp $(CHECK_CFLAGS) $(CFLAGS) $< -o $@ $(STATIC) \
	    $(DEP_LIBS) $(CHECK_LIBS) -lm $(SAN_FLAGS)

check: check-c check-python

check-c: all $(TEST_BIN) $(INTERNAL_BIN) check-exports check-headers
	$(TEST_BIN)
	$(INTERNAL_BIN)
ifneq ($(SANITIZE),1)
	B=$(B) sh tests/sweep_test.sh
	B=$(B) sh tests/driver_test.sh
endif

# Only sf_ symbols may be exported (STYLE.md C11).
check-exports: $(SO_REAL)
	@stray=$$(nm -D --defined-only $(SO_REAL) | awk '$$2 ~ /[TDBRVW]/ {print $$3}' | sed 's/@.*//' \
	   | grep -v -E '^(sf_[a-z0-9]|SHELLFRAG_)' || true); \
	 if [ -n "$$stray" ]; then echo "exported symbols outside the sf_ API: $$stray"; exit 1; fi; \
	 echo "check-exports: only sf_ symbols exported"

# Public headers: C99 -pedantic, C++, and no implicit padding.
check-headers: | $(B)/tests
	@for h in $(HDRS); do \
	  printf '#include "%s"\nint main(void){return 0;}\n' $${h#include/} > $(B)/tests/hdr.c; \
	  $(CC) -std=c99 -pedantic -Werror -Wall -Wextra -Wpadded -Iinclude -fsyntax-only $(B)/tests/hdr.c || exit 1; \
	  cp $(B)/tests/hdr.c $(B)/tests/hdr.cpp; \
	  g++ -std=c++11 -pedantic -Werror -Wall -Iinclude -fsyntax-only $(B)/tests/hdr.cpp || exit 1; \
	done; echo "check-headers: $(words $(HDRS)) headers compile as C99 -pedantic -Wpadded and C++11"

check-python: lib
	@if [ -d bindings/python/tests ]; then \
	  SHELLFRAG_LIBRARY=$(abspath $(SO_REAL)) sh bindings/python/run_tests.sh; \
	else echo "check-python: no Python binding yet"; fi

check-valgrind: all $(TEST_BIN)
	CK_FORK=no SF_TEST_VALGRIND=1 valgrind --quiet --leak-check=full --errors-for-leak-kinds=definite \
	    --error-exitcode=1 $(TEST_BIN)

# ---- main job, benchmarks ----------------------------------------------------------
DEMO_OUT ?= $(B)/demo
demo: all
	sh examples/demo.sh $(B) $(DEMO_OUT)

bench: all $(BENCH_BIN)
	@for s in $(sort $(wildcard bench/bench_*.sh)); do echo "== $$s"; B=$(B) sh $$s || exit 1; done

$(B)/bench/%: bench/%.c $(HDRS) $(SO_LINKS) | $(B)/bench
	$(CC) $(APP_CFLAGS) -O3 -g $< -o $@ -L$(B)/lib -lshellfrag -Wl,-rpath,'$$ORIGIN/../lib' -lm $(DEP_CFLAGS) $(DEP_LIBS)

# ---- set-up ------------------------------------------------------------------------
DEB_PKGS = build-essential pkg-config libgsl-dev libqhull-dev libpng-dev check valgrind \
           abigail-tools python3 python3-numpy python3-scipy python3-matplotlib clang \
           libclang-rt-14-dev doxygen lammps openmpi-bin libopenmpi-dev
deps:
	@missing=$$(for p in $(DEB_PKGS); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || echo $$p; done); \
	if [ -z "$$missing" ]; then echo "deps: all packages present"; else \
	  echo "deps: installing $$missing"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing; fi

# ---- install -----------------------------------------------------------------------
install: all
	install -d $(DESTDIR)$(LIBDIR) $(DESTDIR)$(INCLUDEDIR)/shellfrag $(DESTDIR)$(PCDIR) $(DESTDIR)$(BINDIR)
	install -m 755 $(SO_REAL) $(DESTDIR)$(LIBDIR)/
	ln -sf libshellfrag.so.$(VERSION) $(DESTDIR)$(LIBDIR)/libshellfrag.so.$(SOVERSION)
	ln -sf libshellfrag.so.$(SOVERSION) $(DESTDIR)$(LIBDIR)/libshellfrag.so
	install -m 644 $(STATIC) $(DESTDIR)$(LIBDIR)/
	install -m 644 include/shellfrag.h $(DESTDIR)$(INCLUDEDIR)/
	install -m 644 include/shellfrag/*.h $(DESTDIR)$(INCLUDEDIR)/shellfrag/
	install -m 644 $(PCFILE) $(DESTDIR)$(PCDIR)/
	for b in $(EX_BIN); do install -m 755 $$b $(DESTDIR)$(BINDIR)/; done
	if [ -d bindings/python/shellfrag ]; then install -d $(DESTDIR)$(PYDIR)/shellfrag && \
	  install -m 644 bindings/python/shellfrag/*.py $(DESTDIR)$(PYDIR)/shellfrag/; fi

uninstall:
	rm -f $(DESTDIR)$(LIBDIR)/libshellfrag.so.$(VERSION) $(DESTDIR)$(LIBDIR)/libshellfrag.so.$(SOVERSION) \
	      $(DESTDIR)$(LIBDIR)/libshellfrag.so $(DESTDIR)$(LIBDIR)/libshellfrag.a \
	      $(DESTDIR)$(INCLUDEDIR)/shellfrag.h $(DESTDIR)$(PCDIR)/shellfrag.pc
	rm -rf $(DESTDIR)$(INCLUDEDIR)/shellfrag $(DESTDIR)$(PYDIR)/shellfrag
	for b in $(EX_BIN); do rm -f $(DESTDIR)$(BINDIR)/$$(basename $$b); done

# ---- ABI ---------------------------------------------------------------------------
ABI_BASELINE = abi/libshellfrag-0.1.0.abi
abi-dump: lib
	abidw --headers-dir include/shellfrag --drop-private-types --no-comp-dir-path --no-corpus-path --short-locs --out-file $(ABI_BASELINE) $(SO_REAL)

# abidiff: bit 8 = incompatible change; additions exit 4 and pass (STYLE.md C11).
abi-check: lib
	@if [ ! -f $(ABI_BASELINE) ]; then echo "abi-check: no baseline $(ABI_BASELINE)"; exit 1; fi; \
	abidiff --headers-dir2 include/shellfrag $(ABI_BASELINE) $(SO_REAL) > $(B)/abi-report.txt; rc=$$?; \
	if [ $$((rc & 8)) -ne 0 ] || grep -q -E 'offset changed|member deletion' $(B)/abi-report.txt; then \
	  if grep -q 'ABI: BREAKING' CHANGELOG.md && [ "$(SOVERSION)" != "0.1" ]; then echo "abi-check: break announced, soname $(SOVERSION)"; \
	  else cat $(B)/abi-report.txt; echo "abi-check: ABI break against $(ABI_BASELINE)"; exit 1; fi; \
	elif [ $$((rc & 3)) -ne 0 ]; then cat $(B)/abi-report.txt; echo "abi-check: abidiff failed ($$rc)"; exit 1; \
	else echo "abi-check: compatible with $(ABI_BASELINE) (abidiff $$rc)"; fi

# The reproduction study (docs/reproduction.md) at reduced size, within an hour on two
# cores; `sh examples/study/reproduce.sh $(B) --full` runs the report's sizes (hours).
reproduce: lib examples
	sh examples/study/reproduce.sh $(B)

# The paper's figures from library output (docs/figures/*.png), small defaults.
figures: lib
	rm -rf $(B)/figures/sweep  # cached sweeps would hide changes to the simulation
	sh examples/python/make_figures.sh $(B)

docs:
	@mkdir -p $(B)/docs
	SF_DOCS_OUT=$(B)/docs doxygen docs/Doxyfile

clean:
	rm -rf $(B)
