# shearer-doe: the two commands a new user needs are `make demo` and `make test`.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test bench lint clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/shearer-doe plan experiments/thesis-l16/experiment.toml -o reports/thesis-l16

test: $(STAMP)
	$(BIN)/python -m ruff check shearer_doe tests benchmarks
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python -m pytest -q -m slow tests
	$(BIN)/python -m benchmarks.run_all

lint: $(STAMP)
	$(BIN)/python -m ruff check shearer_doe tests benchmarks
	$(BIN)/python -m ruff format --check shearer_doe tests benchmarks

clean:
	rm -rf $(VENV) build *.egg-info
