# srmesh - one Makefile for the library, the command line, tests, fuzzers and
# benchmarks.
#
#   make                  libraries (decoder static and shared, encoder, render),
#                         the srmesh command and the examples
#   make test             unit, vector, conformance and replay tests
#   make test-stream      the HTTP range client against nginx on loopback
#   make wasm             the decoder as WebAssembly + an ES module (build/wasm)
#   make test-wasm        that module in node against the C library
#   make serve            the web viewer and a demo container on nginx (loopback)
#   make test-browser     the web viewer in headless Chromium against nginx
#   make demo             the main job on a generated mesh
#   make fuzz             libFuzzer harnesses (clang)
#   make fuzz-smoke       each harness for FUZZ_SECONDS on its seed corpus
#   make fuzz-long        each harness for an hour (FUZZ_LONG_SECONDS, FUZZ_RUNS)
#   make bench            decode speed against libdraco, code size, selection, a frame's cost
#   make eval             paper figures, peers and renders into build/eval
#   make vectors          regenerate spec/vectors/draco from libdraco (maintainers)
#   make vectors-container  regenerate spec/vectors/container (maintainers)
#   make install PREFIX=/usr/local
#   make deps             install the Debian packages (apt-get, as root)
#
# config=release (default) | debug | sanitize (ASan + UBSan)

config ?= release
BUILD := build/$(config)
PREFIX ?= /usr/local
FUZZ_SECONDS ?= 30

CC ?= cc
CXX ?= c++
ifeq ($(origin CC),default)
CC := gcc
endif
ifeq ($(origin CXX),default)
CXX := g++
endif
FUZZ_CC ?= clang

ifeq ($(config),release)
OPT := -O2 -DNDEBUG
else ifeq ($(config),debug)
OPT := -O0 -g
else ifeq ($(config),sanitize)
OPT := -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
LDOPT := -fsanitize=address,undefined
else
$(error config must be release, debug or sanitize)
endif

# The decoder is strict C99 everywhere; the rest may use C++17.
DEC_CFLAGS := -std=c99 -Wall -Wextra -pedantic -Werror -fPIC $(OPT)
CXXFLAGS_ALL := -std=c++17 -Wall -Wextra $(OPT) -Ilib
TEST_CFLAGS := -std=c99 -Wall -Wextra -pedantic -Werror $(OPT) -Ilib
ENC_LIBS := -ldraco -lmeshoptimizer -lpthread -lm
RENDER_LIBS := -lpng

DEC_SRC := $(wildcard lib/src/*.c)
DEC_OBJ := $(DEC_SRC:%.c=$(BUILD)/%.o)
ENC_SRC := $(wildcard lib/encoder/*.cpp)
ENC_OBJ := $(ENC_SRC:%.cpp=$(BUILD)/%.o)
RENDER_SRC := $(wildcard lib/render/*.cpp)
RENDER_OBJ := $(RENDER_SRC:%.cpp=$(BUILD)/%.o)
CLI_SRC := $(wildcard examples/srmesh/*.cpp)
CLI_OBJ := $(CLI_SRC:%.cpp=$(BUILD)/%.o)

LIB_A := $(BUILD)/libsrmesh.a
LIB_SO := $(BUILD)/libsrmesh.so
ENC_A := $(BUILD)/libsrmesh-encoder.a
RENDER_A := $(BUILD)/libsrmesh-render.a
CLI := $(BUILD)/srmesh
EXAMPLES := $(BUILD)/examples/decode_base $(BUILD)/examples/stream

C_TESTS := $(patsubst tests/%.c,$(BUILD)/tests/%,$(wildcard tests/test_*.c))
CXX_TESTS := $(patsubst tests/%.cpp,$(BUILD)/tests/%,$(wildcard tests/test_*.cpp))
REPLAY := $(BUILD)/fuzz/replay_draco $(BUILD)/fuzz/replay_container $(BUILD)/fuzz/replay_select
FUZZERS := build/fuzz/fuzz_draco build/fuzz/fuzz_container build/fuzz/fuzz_select

.PHONY: all test test-stream wasm test-wasm serve test-browser demo demo-run cli-check fuzz fuzz-smoke fuzz-long bench bench-count bench-smoke size report study eval vectors vectors-container install deps clean check-c99

all: $(LIB_A) $(LIB_SO) $(ENC_A) $(RENDER_A) $(CLI) $(EXAMPLES)

# ---- library ----------------------------------------------------------------

$(BUILD)/lib/src/%.o: lib/src/%.c lib/srmesh.h $(wildcard lib/src/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(DEC_CFLAGS) -c $< -o $@

# C++ objects see the C99 library's internal headers too (codec_internal.hpp).
$(BUILD)/%.o: %.cpp lib/srmesh.h lib/srmesh_encoder.hpp lib/srmesh_render.hpp $(wildcard lib/src/*.h) $(wildcard lib/encoder/*.hpp) $(wildcard tests/*.hpp)
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS_ALL) -c $< -o $@

$(LIB_A): $(DEC_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(LIB_SO): $(DEC_OBJ)
	$(CC) -shared $(LDOPT) -Wl,-soname,libsrmesh.so.0 $^ -lm -o $@

$(ENC_A): $(ENC_OBJ)
	@rm -f $@
	ar rcs $@ $^

# Images, PNG files, the software renderer and plots: no part of encoding.
$(RENDER_A): $(RENDER_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(CLI): $(CLI_OBJ) $(RENDER_A) $(ENC_A) $(LIB_A)
	$(CXX) $(LDOPT) $^ $(ENC_LIBS) $(RENDER_LIBS) -o $@

$(BUILD)/examples/%: examples/%.c $(LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(TEST_CFLAGS) $< $(LIB_A) -lm $(LDOPT) -o $@

# The HTTP range client: the decoder in one static arena, libcurl for HTTP.
$(BUILD)/examples/stream: examples/stream.c $(LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(TEST_CFLAGS) $< $(LIB_A) -lcurl -lm $(LDOPT) -o $@

# The decoder and the C examples must stay C99-clean with both compilers.
check-c99:
	@for cc in gcc clang; do \
	  for f in $(DEC_SRC) $(wildcard examples/*.c); do \
	    $$cc -std=c99 -Wall -Wextra -pedantic -Werror -Os -Ilib -c $$f -o /dev/null || exit 1; \
	  done; echo "check-c99: $$cc clean"; \
	done

# ---- WebAssembly ---------------------------------------------------------------

# The decoder and srmesh_wasm.c (its entry points for JavaScript, a bump
# allocator over the module's memory) as one wasm32 module with no C library
# linked (wasi-libc gives the headers; memcpy and memset are bulk-memory
# instructions) and two imports, tan and pow, that srmesh.js gives from
# Math; the error texts are left out (srmesh.js names the codes). Linked by wasm-ld itself, then, when binaryen's wasm-opt is here,
# optimised for size. The module must stay within 64 KiB.
WASM := build/wasm
WASM_CC ?= clang
WASM_LD ?= wasm-ld
WASM_OPT ?= wasm-opt
WASM_CFLAGS := --target=wasm32-wasi -std=c99 -Wall -Wextra -pedantic -Werror -Oz -fno-inline -mbulk-memory \
  -DNDEBUG -DSRM_STRIP_ERROR_STRINGS -Ilib
WASM_MAX := 65536
WASM_OBJ := $(DEC_SRC:lib/src/%.c=$(WASM)/obj/%.o) $(WASM)/obj/srmesh_wasm.o

$(WASM)/obj/%.o: lib/src/%.c lib/srmesh.h $(wildcard lib/src/*.h)
	@mkdir -p $(dir $@)
	$(WASM_CC) $(WASM_CFLAGS) -c $< -o $@

$(WASM)/obj/srmesh_wasm.o: examples/web/srmesh_wasm.c lib/srmesh.h
	@mkdir -p $(dir $@)
	$(WASM_CC) $(WASM_CFLAGS) -c $< -o $@

$(WASM)/srmesh.wasm: $(WASM_OBJ) examples/web/srmesh_wasm.imports
	$(WASM_LD) --no-entry --gc-sections --strip-all --compress-relocations -O2 \
	  --allow-undefined-file=examples/web/srmesh_wasm.imports $(WASM_OBJ) -o $@.tmp
	@if command -v $(WASM_OPT) >/dev/null; then \
	  $(WASM_OPT) -Oz --enable-bulk-memory --low-memory-unused $@.tmp -o $@ && rm -f $@.tmp; \
	else mv $@.tmp $@; echo "wasm: $(WASM_OPT) (binaryen) not found: the module is not size-optimised"; fi
	@size=$$(wc -c < $@); echo "wasm: $@ is $$size bytes (limit $(WASM_MAX))"; \
	  if [ $$size -gt $(WASM_MAX) ]; then echo "wasm: the module exceeds $(WASM_MAX) bytes"; rm -f $@; exit 1; fi

$(WASM)/srmesh.js: examples/web/srmesh.js
	@mkdir -p $(dir $@)
	cp $< $@

wasm: $(WASM)/srmesh.wasm $(WASM)/srmesh.js

# The module in node: size, exports, the C library's meshes from as many
# bytes, and the faults srmesh.js must name (scripts/test-wasm.sh).
test-wasm: wasm $(CLI) build/test-stream/bumpy.srm
	@sh scripts/test-wasm.sh $(CLI) $(WASM) build/test-stream/bumpy.srm build/test-wasm

# The web viewer (examples/web: index.html, viewer.js over srmesh.js) and a
# demo container (the bunny `make demo` fetches, or a generated bumpy sphere
# with the npm registry out of reach; segments of two trees, so that the
# view changes the choice) on nginx at 127.0.0.1:SERVE_PORT, in
# the foreground (scripts/serve-web.sh).
SERVE_PORT ?= 8765
build/serve/demo.srm: $(CLI)
	@mkdir -p $(dir $@)
	@mesh=$$(sh scripts/fetch-bunny.sh build/data 2>/dev/null) || { \
	  echo "serve: npm registry out of reach, using a generated mesh"; mesh="--generate bumpy"; }; \
	$(CLI) encode $$mesh --segment-trees 2 -o $@ --quiet > /dev/null

serve: wasm build/serve/demo.srm
	@sh scripts/serve-web.sh $(WASM) build/serve/demo.srm build/serve/work $(SERVE_PORT)

# The viewer in headless Chromium (Debian's chromium, puppeteer-core from
# npm into build/test-browser/node) against nginx on loopback: first
# picture, orbits, 206 responses within the budget, the mesh srmesh decode
# rebuilds after the same steps (scripts/test-browser.sh), on the bumpy
# sphere of test-stream. The screenshot goes to BROWSER_SHOT; the README's
# is `make test-browser BROWSER_SRM=build/serve/demo.srm
# BROWSER_SHOT=docs/web-viewer.png`.
BROWSER_SRM ?= build/test-stream/bumpy.srm
BROWSER_SHOT ?= build/test-browser/viewer.png
test-browser: wasm $(CLI) $(BROWSER_SRM)
	@sh scripts/test-browser.sh $(CLI) $(WASM) $(BROWSER_SRM) build/test-browser $(BROWSER_SHOT)

# ---- tests ------------------------------------------------------------------

$(BUILD)/tests/test_%: tests/test_%.c $(LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(TEST_CFLAGS) $< $(LIB_A) -lcmocka -lm $(LDOPT) -o $@

# C++ tests (cmocka) link the host side too.
$(BUILD)/tests/test_%: $(BUILD)/tests/test_%.o $(RENDER_A) $(ENC_A) $(LIB_A)
	$(CXX) $(LDOPT) $^ $(ENC_LIBS) $(RENDER_LIBS) -lcmocka -o $@

# test_inputs runs the srmesh command too.
$(BUILD)/tests/test_inputs: | $(CLI)

$(BUILD)/fuzz/replay_%: fuzz/fuzz_%.c fuzz/replay.c $(LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(TEST_CFLAGS) $^ -lm $(LDOPT) -o $@

# Each test binary runs as its own target, so that `make -j2 test` runs two
# at once (the encoder's tests spend much of their time on one thread);
# its output goes to a log, printed whole when it ends, after its name and
# how many seconds it took. The longest first.
TEST_ORDER := test_remesh test_codec test_threads
TEST_BINS := $(addprefix $(BUILD)/tests/,$(TEST_ORDER)) $(filter-out $(addprefix $(BUILD)/tests/,$(TEST_ORDER)),$(C_TESTS) $(CXX_TESTS))
TEST_RUNS := $(TEST_BINS:%=%.run)
.PHONY: $(TEST_RUNS)
$(TEST_RUNS): %.run: %
	@t=$$(date +%s); if $< > $<.log 2>&1; then echo "== $< ($$(( $$(date +%s) - t )) s)"; cat $<.log; \
	  else echo "== $< FAILED ($$(( $$(date +%s) - t )) s)"; cat $<.log; exit 1; fi

test: $(TEST_RUNS) $(REPLAY) check-c99 cli-check test-stream test-wasm test-browser
	@echo "== replay: fuzz corpora and known crashers"
	@set -e; for r in $(REPLAY); do name=$${r##*/replay_}; $$r fuzz/corpus/$$name tests/crashers/$$name; done

# ---- demo -------------------------------------------------------------------

# The main job: the Stanford bunny as the npm registry ships it (or, with no
# registry in reach, a generated bumpy sphere) into a container, then decoded
# from prefixes of several sizes.
DEMO := build/demo
demo: $(CLI)
	@mesh=$$(sh scripts/fetch-bunny.sh build/data 2>/dev/null) || { \
	  echo "demo: npm registry out of reach, using a generated mesh"; \
	  mesh="--generate bumpy"; }; \
	$(MAKE) --no-print-directory demo-run DEMO_MESH="$$mesh" DEMO=$(DEMO)

# The demo's steps on DEMO_MESH into DEMO; `make test` runs them on a
# generated mesh (cli-check), so that the main job cannot break unseen.
demo-run: $(CLI)
	@mkdir -p $(DEMO)
	@echo "== srmesh encode $(DEMO_MESH)"
	@$(CLI) encode $(DEMO_MESH) -o $(DEMO)/demo.srm --quiet
	@echo "== srmesh info"
	@$(CLI) info $(DEMO)/demo.srm
	@echo "== srmesh decode --sweep"
	@$(CLI) decode $(DEMO)/demo.srm --sweep 1,2,5,10,20,40,70,100
	@$(CLI) decode $(DEMO)/demo.srm --budget $$(( $$(stat -c %s $(DEMO)/demo.srm) / 2 )) -o $(DEMO)/demo-half.obj
	@echo "== srmesh select: a fifth of the file for a front view lit from the upper right"
	@$(CLI) select $(DEMO)/demo.srm --view 0,0,1 --light 1,1,1 --mode light --budget $$(( $$(stat -c %s $(DEMO)/demo.srm) / 5 )) | tail -4
	@echo "== srmesh render: what that buys, beside the full-rate mesh"
	@$(CLI) render $(DEMO)/demo.srm --view 0,0,1 --light 1,1,1 --mode light --budget $$(( $$(stat -c %s $(DEMO)/demo.srm) / 5 )) --compare -o $(DEMO)/demo.png

# The HTTP range client against nginx on loopback (scripts/test-stream.sh):
# the same OBJ as srmesh decode --budget, and every fault it must name; and
# srmesh.js in node over the same server.
# Segments of two trees, so that views, cameras and lights change the choice.
build/test-stream/bumpy.srm: $(CLI)
	@mkdir -p $(dir $@)
	@$(CLI) encode --generate bumpy --segment-trees 2 -o $@ --quiet > /dev/null

test-stream: $(CLI) $(BUILD)/examples/stream build/test-stream/bumpy.srm wasm
	@sh scripts/test-stream.sh $(CLI) $(BUILD)/examples/stream build/test-stream/bumpy.srm build/test-stream/work $(WASM)

cli-check: $(CLI)
	@rm -rf build/cli-check
	@$(MAKE) --no-print-directory demo-run DEMO_MESH="--generate bumpy" DEMO=build/cli-check > build/cli-check.log 2>&1 || \
	  { cat build/cli-check.log; echo "cli-check: the demo's steps failed"; exit 1; }
	@test -s build/cli-check/demo.png && test -s build/cli-check/demo-half.obj
	@echo "cli-check: encode, info, decode, select and render of a generated mesh: ok"

# ---- fuzzing (clang + libFuzzer) -------------------------------------------

FUZZ_FLAGS := -std=c99 -g -O2 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -Ilib

build/fuzz/fuzz_%: fuzz/fuzz_%.c $(DEC_SRC)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_FLAGS) $^ -lm -o $@

fuzz: $(FUZZERS)

# Long runs, outside CI: each harness for FUZZ_LONG_SECONDS (3600) or, with
# FUZZ_RUNS=N, for N inputs; new inputs go to build/fuzz/work-NAME, not to
# the committed corpora. Two harnesses at a time (FUZZ_JOBS).
FUZZ_LONG_SECONDS ?= 3600
FUZZ_JOBS ?= 2
fuzz-long: fuzz
	FUZZ_LONG_SECONDS=$(FUZZ_LONG_SECONDS) FUZZ_RUNS=$(FUZZ_RUNS) FUZZ_JOBS=$(FUZZ_JOBS) sh scripts/fuzz-long.sh $(FUZZERS)

fuzz-smoke: fuzz
	@set -e; for f in $(FUZZERS); do \
	  name=$${f##*/fuzz_}; work=build/fuzz/work-$$name; mkdir -p $$work; \
	  echo "== $$f for $(FUZZ_SECONDS) s"; \
	  maxlen=; if [ $$name = container ]; then maxlen=-max_len=2048; fi; \
	  $$f -max_total_time=$(FUZZ_SECONDS) $$maxlen -rss_limit_mb=2048 -print_final_stats=1 -dict=fuzz/$$name.dict \
	      $$work fuzz/corpus/$$name; \
	done

# ---- benchmarks --------------------------------------------------------------

$(BUILD)/tests/bench_draco: $(BUILD)/tests/bench_draco.o $(ENC_A) $(LIB_A)
	$(CXX) $(LDOPT) $^ $(ENC_LIBS) -o $@

$(BUILD)/tests/bench_select: tests/bench_select.c $(LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(TEST_CFLAGS) $< $(LIB_A) -lm $(LDOPT) -o $@

# Bench inputs: containers made here from the shared meshes when present.
BENCH_SRM := $(patsubst %,build/bench/%.srm,horse bun_zipper)
build/bench/%.srm: $(CLI)
	@mkdir -p build/bench
	@if [ -f ../shared/meshes/$*.ply ]; then $(CLI) encode ../shared/meshes/$*.ply -o $@ --quiet >/dev/null; \
	 else $(CLI) encode --generate bumpy -o $@ --quiet >/dev/null; fi

$(BUILD)/tests/bench_frames: tests/bench_frames.c $(LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(TEST_CFLAGS) $< $(LIB_A) -lm $(LDOPT) -o $@

# About 10,000 trees (6,700 base faces, three levels): selection and a
# frame's cost at that scale.
build/bench/bumpy-10k.srm: $(CLI)
	@mkdir -p build/bench
	@$(CLI) encode --generate bumpy --base-faces 6700 --levels 3 -o $@ --quiet >/dev/null

bench: $(BUILD)/tests/bench_draco $(BUILD)/tests/bench_select $(BUILD)/tests/bench_frames $(BENCH_SRM) build/bench/bumpy-10k.srm size
	$(BUILD)/tests/bench_draco --json build/bench/decode.json --size-dir build/size
	$(BUILD)/tests/bench_select $(BENCH_SRM) build/bench/bumpy-10k.srm
	$(BUILD)/tests/bench_frames $(BENCH_SRM) build/bench/bumpy-10k.srm

$(BUILD)/tests/decode_count: $(BUILD)/tests/decode_count.o $(ENC_A) $(LIB_A)
	$(CXX) $(LDOPT) $^ $(ENC_LIBS) -o $@

# Instructions of one decode against libdraco's (valgrind): steadier than
# the timings of make bench on a shared machine.
bench-count: $(BUILD)/tests/decode_count $(BENCH_SRM)
	sh scripts/count-decode.sh $(BUILD)/tests/decode_count $(BENCH_SRM)

# A few seconds on a generated mesh: the benchmark still builds and runs.
bench-smoke: $(BUILD)/tests/bench_draco
	$(BUILD)/tests/bench_draco --smoke

# Decoder code size at -Os: host and a Cortex-M4 (if the cross compiler is here).
size:
	@mkdir -p build/size/x86-64 build/size/m4
	@for f in $(DEC_SRC); do gcc -std=c99 -Os -c $$f -o build/size/x86-64/$$(basename $$f .c).o || exit 1; done
	@size -t build/size/x86-64/*.o > build/size/x86-64.txt
	@echo "decoder code size (text data bss dec), x86-64 gcc -Os:"; tail -1 build/size/x86-64.txt
	@if command -v arm-none-eabi-gcc >/dev/null; then \
	  for f in $(DEC_SRC); do arm-none-eabi-gcc -std=c99 -Os -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -ffreestanding -isystem scripts/freestanding \
	    -mfpu=fpv4-sp-d16 -c $$f -o build/size/m4/$$(basename $$f .c).o || exit 1; done; \
	  arm-none-eabi-size -t build/size/m4/*.o > build/size/m4.txt; \
	  echo "decoder code size, Cortex-M4 arm-none-eabi-gcc -Os:"; tail -1 build/size/m4.txt; \
	fi

# Per-mesh codec figures (sizes, times, fit, PSNR at 1/2/4/8 bits per vertex).
$(BUILD)/tests/codec_report: $(BUILD)/tests/codec_report.o $(ENC_A) $(LIB_A)
	$(CXX) $(LDOPT) $^ $(ENC_LIBS) -o $@

report: $(BUILD)/tests/codec_report
	$(BUILD)/tests/codec_report

# Where the SPIHT bits of the bench containers go, and what adaptive
# contexts would save on them (ideal code lengths).
$(BUILD)/tests/stream_study: $(BUILD)/tests/stream_study.o $(LIB_A)
	$(CXX) $(LDOPT) $^ -lm -o $@

study: $(BUILD)/tests/stream_study $(BENCH_SRM)
	$(BUILD)/tests/stream_study $(BENCH_SRM)

# The evaluation: paper figures, Draco and meshoptimizer on the same meshes,
# renders; CSV and PNG files under build/eval (EVAL_ARGS=--quick, --mesh NAME).
$(BUILD)/tests/eval: $(BUILD)/tests/eval.o $(RENDER_A) $(ENC_A) $(LIB_A)
	$(CXX) $(LDOPT) $^ $(ENC_LIBS) $(RENDER_LIBS) -lz -o $@

eval: $(BUILD)/tests/eval
	$(BUILD)/tests/eval $(EVAL_ARGS)

# ---- vectors -----------------------------------------------------------------

$(BUILD)/tests/make_vectors: $(BUILD)/tests/make_vectors.o $(ENC_A) $(LIB_A)
	$(CXX) $(LDOPT) $^ $(ENC_LIBS) -o $@

# The container vectors are frozen on their own: "make vectors" rewrites the
# Draco ones only, "make vectors-container" the container ones.
vectors: $(BUILD)/tests/make_vectors
	@mkdir -p spec/vectors/draco fuzz/corpus/draco
	$(BUILD)/tests/make_vectors spec/vectors/draco
	cp spec/vectors/draco/*.drc fuzz/corpus/draco/

vectors-container: $(BUILD)/tests/make_vectors
	@mkdir -p spec/vectors/container fuzz/corpus/container build/vectors-draco
	$(BUILD)/tests/make_vectors build/vectors-draco spec/vectors/container
	cp spec/vectors/container/*.srm fuzz/corpus/container/

# ---- install ------------------------------------------------------------------

install: $(LIB_A) $(LIB_SO) $(ENC_A) $(RENDER_A) $(CLI)
	install -d $(DESTDIR)$(PREFIX)/include $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/bin
	install -m 644 lib/srmesh.h lib/srmesh_encoder.hpp lib/srmesh_render.hpp $(DESTDIR)$(PREFIX)/include/
	install -m 644 $(LIB_A) $(ENC_A) $(RENDER_A) $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(LIB_SO) $(DESTDIR)$(PREFIX)/lib/libsrmesh.so.0
	ln -sf libsrmesh.so.0 $(DESTDIR)$(PREFIX)/lib/libsrmesh.so
	install -m 755 $(CLI) $(DESTDIR)$(PREFIX)/bin/
	sed -e 's|@PREFIX@|$(PREFIX)|g' scripts/srmesh.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/srmesh.pc
	sed -e 's|@PREFIX@|$(PREFIX)|g' scripts/srmesh-encoder.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/srmesh-encoder.pc
	sed -e 's|@PREFIX@|$(PREFIX)|g' scripts/srmesh-render.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/srmesh-render.pc

deps:
	sh scripts/install-deps.sh

clean:
	rm -rf build
