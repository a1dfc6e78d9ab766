#!/usr/bin/env bash
# Installs what is missing, builds handpose twice (plain with -Werror, and with AddressSanitizer +
# UBSan) and runs every test in both, then the unit tests of the plain build under valgrind's
# memcheck. This is the README's test command; .ci/run calls it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash docker/install-deps.sh build test
# The browser test drives Debian's chromium (test.txt) with playwright-core from npm. Debian's
# npm is its own package; a NodeSource nodejs carries npm and conflicts with it.
command -v npm >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
  apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null; }
npm ci --prefix tests/browser --no-audit --no-fund --loglevel=error
jobs=$(nproc)
for cfg in plain asan; do
  dir=build/ci-$cfg
  opts=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DHP_WERROR=ON)
  # bench_pose --ab against this very revision: the A/B harness must find identical output
  [[ $cfg == plain ]] && opts+=(-DHP_BENCH_BASELINE=HEAD)
  [[ $cfg == asan ]] && opts+=(-DHP_SANITIZE=ON -DHP_BENCH=OFF)
  echo "== $cfg build" >&2
  cmake -S . -B "$dir" "${opts[@]}" >/dev/null
  cmake --build "$dir" -j"$jobs"
  echo "== $cfg tests" >&2
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir "$dir" --output-on-failure -j"$jobs"
done
echo "== memcheck (unit tests of the plain build)" >&2
bash tests/memcheck.sh build/ci-plain
