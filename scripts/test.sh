#!/usr/bin/env bash
# What `make test` runs, after `make venv assets`: one line per stage, each timed; a table of the
# stage times is printed at the end (also when a stage fails).
# The link check runs after the PDF (the front page links it once it exists).
# Each notebook is executed once: by the book build (static explorers and their frames are
# written then); nbval then compares the build's executed copies (_build/jupyter_execute) with the
# saved outputs (book/conftest.py --nbval-saved-run), with nbval's own markers and comparison.
# The unit tests run beside the PDF and the browser suite, at a lower priority (nice): the browser
# waits on chromium and JupyterLab about half the time, and the unit tests fill those gaps
# (neither reads what the other writes). The book build runs alone: it keeps both cores busy.
# `bash scripts/test.sh fast` runs the unit tests only, without the slow ones (`make test-fast`).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=.venv/bin
export PYTHONHASHSEED=0   # same example order in every pytest-xdist worker
unit=("$bin/pytest" -q -n 2 --dist worksteal --durations=15 tests)   # unit tests and doctests, on 2 processes; the 15 slowest listed

t0=$(date +%s)
times=()
failed=""
bg=""
table() {
  [ -z "$bg" ] || kill -- "-$bg" 2>/dev/null || true
  echo "== stage times (wall clock; the unit tests ran beside the stages after nbval)"
  printf '%s\n' "${times[@]}"
  printf '%6d s  %s\n' $(($(date +%s) - t0)) "in all"
  [ -z "$failed" ] || echo "FAILED: $failed"
}
trap table EXIT

record() {  # record NAME START RC
  times+=("$(printf '%6d s  %s%s' $(($(date +%s) - $2)) "$1" "$([ "$3" -eq 0 ] || echo "  (failed, exit $3)")")")
  if [ "$3" -ne 0 ]; then failed=$1; exit "$3"; fi
}

stage() {  # stage NAME COMMAND...: run, time, record; the first failure ends the run
  local name=$1 start rc=0
  shift
  echo "== $name"
  start=$(date +%s)
  "$@" || rc=$?
  record "$name" "$start" "$rc"
}

# `fast`: the tests marked slow (kernels, make, nbval, a cluster, recomputed stored data:
# pyproject.toml lists the marker) left out
if [ "${1:-}" = fast ]; then
  stage "unit tests and doctests, not slow (make test-fast)" "${unit[@]}" -m "not slow"
  exit 0
fi
stage "book build (warnings are errors; executes every notebook, two at a time)" \
  "$bin/python" scripts/build.py . --all -W -n --keep-going
stage "saved notebook outputs vs the build's run (nbval comparison)" \
  "$bin/pytest" -q --nbval-saved-run _build/jupyter_execute book

# the unit tests in the background (own process group, so a failure elsewhere stops them too)
log=_build/unit-tests.log
unit_start=$(date +%s)
set -m
nice -n 10 "${unit[@]}" >"$log" 2>&1 &
bg=$!
set +m
echo "== unit tests and doctests: started beside the next stages (output in $log)"

stage "the book as one PDF (make pdf)" make --no-print-directory pdf
stage "PDF checks (tests/pdf_checks.py)" "$bin/pytest" -q tests/pdf_checks.py
stage "link check of the built site (scripts/links.py)" "$bin/python" scripts/links.py
stage "browser suite (tests/browser: built site, live JupyterLab; no network)" bash scripts/browser.sh

echo "== unit tests and doctests (waiting for them to end)"
rc=0
wait "$bg" || rc=$?
bg=""
cat "$log"
record "unit tests and doctests (beside the PDF and browser stages)" "$unit_start" "$rc"
