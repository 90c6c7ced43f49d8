# The two commands of the README: `make demo` and `make test`. Each installs what is missing.
BUILD ?= build
ASAN_BUILD ?= build-asan
DEMO_OUT ?= out/demo
CMAKE_FLAGS ?=
# Warnings are errors in every tree the Makefile configures (CI included); WERROR=OFF to relax.
WERROR ?= ON
# Unity builds (CMake batches of 8 sources per target) in every tree the Makefile configures: about
# half the compile time of a fresh tree; UNITY=OFF for a tree where single files are edited often.
UNITY ?= ON
# The sanitizer tree's compiler: Clang builds it in half GCC's time (instrumented -O1 objects) and
# checks the sources with a second compiler's warnings; SANITIZE_CXX=g++ SANITIZE_CC=gcc for GCC's.
SANITIZE_CC ?= clang
SANITIZE_CXX ?= clang++

.PHONY: all deps build test test-fast sanitize tsan demo bench clean

all: build

deps:
	@bash scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DANICOAT_WERROR=$(WERROR) -DCMAKE_UNITY_BUILD=$(UNITY) $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(BUILD)

# The whole suite: the release build, then the sanitizer build (ASan + UBSan).
test: build
	ctest --test-dir $(BUILD) --output-on-failure -j 2
	@$(MAKE) --no-print-directory sanitize

test-fast: build
	ctest --test-dir $(BUILD) --output-on-failure -j 2

sanitize: deps
	@# A tree configured with another compiler starts afresh: CMake would drop the -D options
	@# below when it deletes the cache itself on a compiler change.
	@cxx=$$(command -v $(SANITIZE_CXX)); if [ -f $(ASAN_BUILD)/CMakeCache.txt ] && \
	  ! grep -q "^CMAKE_CXX_COMPILER:[A-Z]*=$$cxx$$" $(ASAN_BUILD)/CMakeCache.txt; then \
	  echo "anicoat: $(ASAN_BUILD) was configured with another compiler; configuring it afresh with $$cxx"; \
	  rm -rf $(ASAN_BUILD)/CMakeCache.txt $(ASAN_BUILD)/CMakeFiles; fi
	@cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DANICOAT_SANITIZE=ON \
	  -DCMAKE_C_COMPILER=$(SANITIZE_CC) -DCMAKE_CXX_COMPILER=$(SANITIZE_CXX) -DANICOAT_BUILD_BENCH=OFF -DANICOAT_WERROR=$(WERROR) -DCMAKE_UNITY_BUILD=$(UNITY) $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(ASAN_BUILD)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 \
	  ctest --test-dir $(ASAN_BUILD) --output-on-failure -j 2

# ThreadSanitizer over the suite's fast cases (not part of `make test`).
tsan: deps
	@cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DANICOAT_TSAN=ON \
	  -DANICOAT_BUILD_BENCH=OFF -DANICOAT_WERROR=$(WERROR) -DCMAKE_UNITY_BUILD=$(UNITY) $(CMAKE_FLAGS) >/dev/null
	@cmake --build build-tsan
	TSAN_OPTIONS=halt_on_error=1:suppressions=$(CURDIR)/tests/tsan.supp ctest --test-dir build-tsan --output-on-failure -j 2 -LE slow

demo: build
	$(BUILD)/app/anicoat demo --out $(DEMO_OUT)

bench: build
	@for b in $(BUILD)/bench/anicoat_bench_*; do [ -x "$$b" ] && "$$b"; done

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)
