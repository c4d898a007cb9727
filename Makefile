# The README's two commands. Each sets everything up first (third_party/install-deps is
# idempotent and incremental), so either works alone on a fresh clone.
.PHONY: setup demo test test-cpp test-python bench wheel wheel-check test-debian13 clean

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
	.venv/bin/python -m pytest -q

bench: setup
	cmake -S . -B build/dev -DLISSE_BENCH=ON > /dev/null
	cmake --build build/dev --target osd_bench osd_tessellate_bench openmesh_bench cgal_bench implicit_phases
	@for b in benchmarks/bench_*.py; do echo "== $$b"; .venv/bin/python $$b || exit 1; done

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
