#!/usr/bin/env bash
# memcheck.sh [BUILD_DIR] - every unit test (the programs under tests/unit) under valgrind's
# memcheck, through CTest's memcheck mode on an existing build (default build/ci-plain, the
# plain build tests/run.sh makes). A test fails on any memcheck error (invalid reads or writes,
# uses of uninitialised values, bad frees) and on any definite or indirect leak.
# Under memcheck's ~25x slowdown the heaviest tests run the same checks on fewer cases:
# z-buffer oracles at 256 px instead of 512-1024, a tenth of the random queries and scenes.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build/ci-plain}
[[ -f $dir/CTestTestfile.cmake ]] || { echo "memcheck: no build in $dir (run tests/run.sh first)" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "memcheck: valgrind is not installed" >&2; exit 2; }
dir=$(cd "$dir" && pwd)
# CTest's memcheck mode reads its command from the dashboard configuration file.
cat >"$dir/DartConfiguration.tcl" <<CONF
SourceDirectory: $(pwd)
BuildDirectory: $dir
MemoryCheckType: Valgrind
MemoryCheckCommand: $(command -v valgrind)
MemoryCheckCommandOptions: -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect --show-leak-kinds=definite,indirect --num-callers=30
CONF
# the unit tests: programs, not scripts (valgrind would check bash)
unit='^(test_render_basic|test_build|test_split|model_test_|render_|search_test_|store_test_|stress\.test_|synth_(determinism|ongrid|segment|errors)$|vision\.unit$)'
rc=0
HP_TEST_SCALE=10 HP_PIXELS=256 HP_SYNTH_SEEDS=15 HP_SYNTH_POSES=8 \
  ctest --test-dir "$dir" -T memcheck -R "$unit" -j"$(nproc)" --output-on-failure || rc=$?
n=$(ctest --test-dir "$dir" -N -R "$unit" | sed -n 's/^Total Tests: //p')
for log in "$dir"/Testing/Temporary/MemoryChecker.*.log; do
  [[ -s $log ]] || continue
  echo "== memcheck report $log" >&2
  cat "$log" >&2
  rc=1
done
echo "memcheck: $n unit tests under valgrind, $( ((rc)) && echo failures || echo 'no errors, no leaks')"
exit $rc
