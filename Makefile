# moorline: `make demo` runs the paper's Case A end to end (statics, then the FMU through
# fmpy at 6 m / 10 s), `make test` runs the tests, `make bench` the benchmarks, `make report`
# the paper-reproduction report (build/validation/paper.md).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test bench report clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(PY) -m moorline static xiong2016-A
	$(PY) examples/fmu_demo.py --out build/demo

test: $(STAMP)
	$(PY) -m pytest -q

bench: $(STAMP)
	$(PY) benchmarks/bench_static.py
	$(PY) benchmarks/bench_dynamics.py
	$(PY) benchmarks/bench_fmu.py
	$(PY) benchmarks/vs_moordyn.py

report: $(STAMP)
	$(PY) validation/paper.py

clean:
	rm -rf $(VENV) build *.egg-info
