#!/usr/bin/env bash
# What `make test` runs, after `make venv assets`: one line per stage, each timed; a table of the
# stage times is printed at the end (also when a stage fails).
# The link check runs after the PDF (the front page links it once it exists).
# Each notebook is executed once: by the book build (static explorers and their frames are
# written then); nbval then compares the build's executed copies (_build/jupyter_execute) with the
# saved outputs (book/conftest.py --nbval-saved-run), with nbval's own markers and comparison.
# The unit tests run beside the PDF and the browser suite, at a lower priority (nice): the browser
# waits on chromium and JupyterLab, and the unit tests fill those gaps
# (neither reads what the other writes). The book build runs alone: it keeps both cores busy.
# `bash scripts/test.sh fast` runs the unit tests only, without the slow ones (`make test-fast`).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=.venv/bin
export PYTHONHASHSEED=0   # same example order in every pytest-xdist worker
unit=("$bin/pytest" -q -n 2 --dist worksteal --durations=15 tests)   # unit tests and doctests, on 2 processes; the 15 slowest listed

# CPU seconds the machine's processes have used since boot, all of them (user, nice, system, irq;
# /proc/stat, in USER_HZ ticks); 0 where there is no /proc/stat
cpu() { awk -v hz="$(getconf CLK_TCK 2>/dev/null || echo 100)" '/^cpu /{printf "%d", ($2+$3+$4+$7+$8)/hz}' /proc/stat 2>/dev/null || echo 0; }
cores=$(nproc 2>/dev/null || echo 1)

t0=$(date +%s)
c0=$(cpu)
times=()
failed=""
bg=""
beside=""   # said under the table once the unit tests run beside other stages
table() {
  [ -z "$bg" ] || kill -- "-$bg" 2>/dev/null || true
  echo "== stage times (wall clock, and CPU time of every process on the machine meanwhile)"
  [ -z "$beside" ] || echo "   $beside"
  printf '%s\n' "${times[@]}"
  local wall=$(($(date +%s) - t0))
  printf '%6d s  %6d CPU-s  %s\n' "$wall" $(($(cpu) - c0)) "in all, of $((wall * cores)) CPU-s on $cores cores"
  [ -z "$failed" ] || echo "FAILED: $failed"
}
trap table EXIT

record() {  # record NAME START START_CPU RC
  times+=("$(printf '%6d s  %6d CPU-s  %s%s' $(($(date +%s) - $2)) $(($(cpu) - $3)) "$1" \
             "$([ "$4" -eq 0 ] || echo "  (failed, exit $4)")")")
  if [ "$4" -ne 0 ]; then failed=$1; exit "$4"; fi
}

stage() {  # stage NAME COMMAND...: run, time, record; the first failure ends the run
  local name=$1 start start_cpu rc=0
  shift
  echo "== $name"
  start=$(date +%s)
  start_cpu=$(cpu)
  "$@" || rc=$?
  record "$name" "$start" "$start_cpu" "$rc"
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
unit_cpu=$(cpu)
beside="the unit tests ran beside the stages after nbval, so their CPU time is in those stages' too"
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
record "unit tests and doctests (beside the PDF and browser stages)" "$unit_start" "$unit_cpu" "$rc"
