# The README's two commands. Each sets everything up first (third_party/install-deps is
# idempotent and incremental), so either works alone on a fresh clone.
.PHONY: setup demo test test-cpp test-python bench wheel wheel-check test-debian13 sanitize-build test-sanitize fuzz fuzz-short clean

setup:
	@third_party/install-deps

demo: setup
	.venv/bin/lisse demo -o gallery

test: setup
	@$(MAKE) --no-print-directory test-cpp
	@$(MAKE) --no-print-directory test-python

test-cpp:
	cmake --build build/dev
	ctest --test-dir build/dev --output-on-failure

test-python:
	LISSE_TEST_RSS=1 .venv/bin/python -m pytest -q

bench: setup
	cmake -S . -B build/dev -DLISSE_BENCH=ON > /dev/null
	cmake --build build/dev --target osd_bench osd_tessellate_bench openmesh_bench cgal_bench implicit_phases
	@failed=""; for b in benchmarks/bench_*.py; do echo "== $$b"; .venv/bin/python $$b || failed="$$failed $$b"; done; \
	if [ -n "$$failed" ]; then echo "== goals missed or errors in:$$failed"; exit 1; fi

# AddressSanitizer + UndefinedBehaviorSanitizer build of the C++ tests and the fuzz targets, with
# Debian's clang (installed when missing), in its own folder build/sanitize.
SANITIZE_FLAGS = -fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined \
                 -fno-omit-frame-pointer -g
sanitize-build: setup
	@command -v clang++ >/dev/null && [ -e /usr/lib/llvm-14/lib/clang/14.0.6/lib/linux/libclang_rt.fuzzer-x86_64.a ] || \
	  { echo "make: installing clang and its sanitizer runtimes"; \
	    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends clang libclang-rt-14-dev >/dev/null; }
	@[ -f build/sanitize/CMakeCache.txt ] || CC=clang CXX=clang++ cmake -S . -B build/sanitize -G Ninja \
	  -DCMAKE_BUILD_TYPE=Release -DLISSE_PYTHON=OFF -DLISSE_TESTS=ON -DLISSE_FUZZ=ON \
	  -DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" > /dev/null
	cmake --build build/sanitize

# The C++ tests under the sanitizers (the find_package examples build without them: left out).
test-sanitize: sanitize-build
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir build/sanitize --output-on-failure -E '^cpp_example'

# Every fuzz target for FUZZ_SECONDS each (default 300; CI runs fuzz-short: 15 s each from a
# fixed seed, so a CI run repeats the inputs already tried).
FUZZ_SECONDS ?= 300
fuzz: sanitize-build
	fuzz/run $(FUZZ_SECONDS)

fuzz-short:
	@FUZZ_SEED=1 $(MAKE) --no-print-directory fuzz FUZZ_SECONDS=15

# Binary wheels (3.10, 3.11, 3.12+ abi3) repaired by auditwheel, and the sdist, into dist/.
wheel: setup
	packaging/build-wheels

# The wheel in a bare Debian 12 root and in a fresh venv of each interpreter (root only).
wheel-check: wheel
	packaging/wheel-check

# make test inside a bare Debian 13 root with that release's packages (root only; slow).
test-debian13:
	packaging/test-debian trixie

# --one-file-system: never follow a bind mount a killed root check may have left under build/.
clean:
	rm -rf --one-file-system build dist .venv gallery
