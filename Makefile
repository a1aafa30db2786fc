# taichi_sph — each target sets itself up from a fresh clone.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
OUT    ?= out
export TI_LOG_LEVEL ?= warn

.PHONY: setup demo test stress bench bench-pysph media study clean

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; v=sys.version_info[:2]; sys.exit(0 if (3,10)<=v<=(3,12) else "taichi_sph needs Python 3.10-3.12 (Taichi wheels); found %d.%d" % v)'
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	@touch $(STAMP)

setup: $(STAMP)
	@bash tools/ensure_vulkan.sh

demo: setup
	$(PY) -m taichi_sph run sod --out $(OUT)/sod --figure
	@echo "demo: snapshots and profile figure under $(OUT)/sod/"

# two workers (pytest-xdist): most of a test's time is one-threaded JIT compilation, so two
# processes on two cores halve the suite (measured: 18.7 min serial, 9.2 min with -n 2)
TEST_WORKERS ?= 2
test: setup
	$(PY) -m pytest -q -m "not slow" -n $(TEST_WORKERS) --durations=15

# the slow tests, the stability matrix among them; its results become media/stability.md
stress: setup
	@mkdir -p $(OUT) && rm -f $(OUT)/stability.jsonl
	STABILITY_RESULTS=$(abspath $(OUT))/stability.jsonl $(PY) -m pytest -q -m slow; status=$$?; \
	$(PY) tools/stability_matrix.py --from $(OUT)/stability.jsonl --out media/stability.md; \
	exit $$status

bench: setup
	$(PY) -m taichi_sph bench --jit --out media/benchmark.md

# PySPH in its own environment (not a dependency), then both codes side by side
BENCH_VENV := .bench-venv
bench-pysph: setup
	[ -x $(BENCH_VENV)/bin/pysph ] || { $(PYTHON) -m venv $(BENCH_VENV) && $(BENCH_VENV)/bin/pip install -q pysph; }
	$(PY) benchmarks/pysph_side_by_side.py --pysph-python $(BENCH_VENV)/bin/python --repeats 5 --beside 3 --out media/pysph_side_by_side.md

# what the README shows: figures, movies and stills, then the accuracy-vs-cost study
media: setup
	$(PY) tools/make_media.py
	$(PY) -m taichi_sph study --out media/study

study: setup
	$(PY) -m taichi_sph study --out media/study

clean:
	rm -rf $(OUT) .pytest_cache
