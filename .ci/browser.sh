#!/usr/bin/env bash
# Browser tests of `sightline view` and report.html (issue 12): Debian's chromium driven by
# playwright-core from npm (which uses the system browser and downloads nothing). Installs
# chromium and node only when missing, playwright-core (pinned, tests/browser/package-lock.json)
# only when missing; builds the release binary; runs the tests; stops everything it started
# (the tests run in a process group of their own, killed on exit).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never

if [ ! -x /usr/bin/chromium ] || ! command -v node >/dev/null; then
    echo "== installing chromium and node (Debian packages)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    pkgs=()
    [ -x /usr/bin/chromium ] || pkgs+=(chromium)
    command -v node >/dev/null || pkgs+=(nodejs npm)
    apt-get install -y -qq --no-install-recommends "${pkgs[@]}" >/dev/null
fi
if [ ! -f tests/browser/node_modules/playwright-core/package.json ]; then
    echo "== installing playwright-core (npm ci)"
    (cd tests/browser && npm ci --no-audit --no-fund --ignore-scripts --loglevel=error)
fi

echo "== browser tests (chromium $(/usr/bin/chromium --version 2>/dev/null | awk '{print $2}'), node $(node --version))"
cargo build --release --bin sightline --quiet
cd tests/browser
setsid node --test --test-concurrency=1 --test-timeout=150000 view.test.mjs report.test.mjs &
tests=$!
trap 'kill -TERM -- -"$tests" 2>/dev/null || true' EXIT
# A hung browser must not hold CI: the tests take about a minute.
( sleep 170; echo "browser tests: still running after 170 s, stopped" >&2; kill -TERM -- -"$tests" 2>/dev/null ) &
watchdog=$!
status=0
wait "$tests" || status=$?
kill "$watchdog" 2>/dev/null || true
wait "$watchdog" 2>/dev/null || true
trap - EXIT
kill -TERM -- -"$tests" 2>/dev/null || true
exit "$status"
