#!/usr/bin/env bash
# What `make test` runs, after `make venv assets`: one line per stage, each timed by `stage`;
# a table of the stage times is printed at the end (also when a stage fails).
# Each notebook is executed once: by the book build (static explorers and their frames are
# written then); nbval then compares the build's executed copies (_build/jupyter_execute) with the
# saved outputs (book/conftest.py --nbval-saved-run), with nbval's own markers and comparison.
# `bash scripts/test.sh fast` runs the first stage only, without the slow tests (`make test-fast`).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=.venv/bin
export PYTHONHASHSEED=0   # same example order in every pytest-xdist worker

times=()
failed=""
table() {
  echo "== stage times"
  printf '%s\n' "${times[@]}"
  [ -z "$failed" ] || echo "FAILED: $failed"
}
trap table EXIT

stage() {  # stage NAME COMMAND...: run, time, record; the first failure ends the run
  local name=$1 start rc=0
  shift
  echo "== $name"
  start=$(date +%s)
  "$@" || rc=$?
  times+=("$(printf '%6d s  %s%s' $(($(date +%s) - start)) "$name" "$([ "$rc" -eq 0 ] || echo "  (failed, exit $rc)")")")
  if [ "$rc" -ne 0 ]; then failed=$name; exit "$rc"; fi
}

# unit tests and doctests, on 2 processes (pytest-xdist); `fast` leaves out the tests marked slow
# (kernels, make, nbval, a cluster, recomputed stored data: pyproject.toml lists the marker)
if [ "${1:-}" = fast ]; then
  stage "unit tests and doctests, not slow (make test-fast)" "$bin/pytest" -q -n 2 --dist worksteal -m "not slow" tests
  exit 0
fi
stage "unit tests and doctests" "$bin/pytest" -q -n 2 --dist worksteal tests
stage "book build (warnings are errors; executes every notebook, two at a time)" \
  "$bin/python" scripts/build.py . --all -W -n --keep-going
stage "saved notebook outputs vs the build's run (nbval comparison)" \
  "$bin/pytest" -q --nbval-saved-run _build/jupyter_execute book
stage "the book as one PDF (make pdf)" make --no-print-directory pdf
stage "PDF checks (tests/pdf_checks.py)" "$bin/pytest" -q tests/pdf_checks.py
stage "browser suite (tests/browser: built site, live JupyterLab; no network)" bash scripts/browser.sh
