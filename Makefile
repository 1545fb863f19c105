# marineopt: every target bootstraps its own virtual environment in .venv/.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: venv test render bench validate figures clean

venv: $(STAMP)

# Re-install only when the project metadata changes; fast no-op otherwise.
$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,reference]'
	touch $(STAMP)

# The extras the tests exercise (Dask cluster, video, Parquet), re-installed when the
# project metadata changes.
TEST_STAMP := $(VENV)/.installed-test

$(TEST_STAMP): $(STAMP) pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[test,reference,distributed,video,sweep]'
	touch $(TEST_STAMP)

# Headless Chromium (Debian package) for tests/test_report_browser.py; installed only if
# missing (needs root and the Debian mirror; without it those tests fail, they never skip).
test: $(TEST_STAMP)
	command -v chromium >/dev/null || (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium)
	$(BIN)/python -m pytest -n 2 -q

render: $(STAMP)
	$(BIN)/marineopt render --out render.png --overwrite

validate: $(STAMP)
	$(BIN)/marineopt validate --out validation-report --overwrite

# The paper's figure set (colour plate, Fig. 3, 4, 6) as contact sheets, as the README shows them.
FIGURES_DIR ?= docs/images/figures

figures: $(STAMP)
	$(BIN)/marineopt figures --out $(FIGURES_DIR) --overwrite

# Mitsuba's LLVM variants need a libLLVM that Dr.Jit 1.5 can use (14 is refused, 15
# aborts on llvm.minimum; checked with 19): installed once, only if missing and root.
LIBLLVM ?= libllvm19

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,reference,bench,distributed]'
	@if ls /usr/lib/*-linux-gnu/libLLVM*.so.$(patsubst libllvm%,%,$(LIBLLVM))* >/dev/null 2>&1; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
		apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(LIBLLVM); \
	else echo "make bench: $(LIBLLVM) missing (apt-get install $(LIBLLVM) as root); Mitsuba may fall back to scalar_rgb"; fi
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) build *.egg-info
