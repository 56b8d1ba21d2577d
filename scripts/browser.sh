#!/usr/bin/env bash
# The browser suite: tests/browser/site_checks.py against the built site in _build/html, and
# tests/browser/live_lab.py (JupyterLab: every notebook opened and read, the chapters run whole, one control of each explorer moved live):
# Debian's chromium driven by Playwright, the network off (unshare -n, loopback up), on two processes.
# Installs chromium with apt when it is missing and we are root; otherwise fails clearly.
# Extra arguments go to pytest (e.g. -k ch3). Last line: "browser: N passed, M failed".
set -euo pipefail
cd "$(dirname "$0")/.."
bin=.venv/bin

if [ ! -f _build/html/index.html ]; then
  echo "browser: no built site in _build/html: run 'make book' first" >&2
  echo "browser: 0 passed, 1 failed"; exit 1
fi
if ! command -v chromium >/dev/null; then
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
    echo "installing Debian's chromium for the browser suite"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium </dev/null
  else
    echo "browser: the suite needs Debian's chromium: sudo apt-get install chromium" \
         "(never 'playwright install')" >&2
    echo "browser: 0 passed, 1 failed"; exit 1
  fi
fi

# site_checks.py: the built site; live_lab.py: JupyterLab on copies of the notebooks
# two processes, one per group (pytest-xdist --dist loadgroup): the site checks (the reader checks,
# axe-core and layout, last, on the pages the others loaded), and the JupyterLab tests;
# each waits on its browser or kernel much of the time
suite="$bin/pytest -p no:cacheprovider -q -n 2 --dist loadgroup --durations=15 tests/browser/site_checks.py tests/browser/live_lab.py $*"
if command -v ip >/dev/null && unshare -n true 2>/dev/null; then
  unshare -n sh -c "ip link set lo up && $suite"
else
  echo "(unshare -n or ip not available here: the suite still fails on any request that leaves 127.0.0.1)"
  $suite
fi
