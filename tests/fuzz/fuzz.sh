#!/usr/bin/env bash
# Fuzzes each handpose libFuzzer target for as long as asked: builds them with clang, libFuzzer,
# AddressSanitizer and UBSan (the libraries instrumented too) in BUILD, then runs each target
# for SECONDS over a scratch copy of its committed corpus (new inputs never touch the corpus).
# Prints executions and findings per target; exits 1 if any target found a crash, leak or hang.
#   bash tests/fuzz/fuzz.sh [--seconds N] [--build DIR] [scene blob http vision]
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=60 build=build/fuzz targets=()
while (($#)); do
  case $1 in
    --seconds) seconds=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    scene|blob|http|vision) targets+=("$1"); shift ;;
    *) echo "usage: $0 [--seconds N] [--build DIR] [scene blob http vision]" >&2; exit 2 ;;
  esac
done
((${#targets[@]})) || targets=(scene blob http vision)
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
cmake -S . -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DHP_FUZZ=ON \
  -DHP_BENCH=OFF -DHP_GEOS_TESTS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" >/dev/null
declare -A bin=([scene]=fuzz_scene [blob]=fuzz_blob [http]=fuzz_http [vision]=fuzz_decode)
declare -A maxlen=([scene]=8192 [blob]=4096 [http]=8192 [vision]=65536)
names=()
for t in "${targets[@]}"; do names+=("${bin[$t]}"); done
cmake --build "$build" -j"$(nproc)" --target "${names[@]}" >/dev/null
status=0
for t in "${targets[@]}"; do
  exe=$(find "$build/tests/fuzz/$t" -maxdepth 1 -name "${bin[$t]}" -type f | head -1)
  work="$build/fuzz-work/$t"
  rm -rf "$work" && mkdir -p "$work/corpus" "$work/findings"
  cp tests/fuzz/$t/corpus/* "$work/corpus/"
  log="$work/log.txt"
  rc=0
  ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$exe" -max_total_time="$seconds" -max_len="${maxlen[$t]}" -timeout=20 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$work/findings/" "$work/corpus" >"$log" 2>&1 || rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  found=$(find "$work/findings" -type f | wc -l)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  echo "fuzz $t: ${seconds}s, ${execs:-0} executions, $cov, corpus $(ls "$work/corpus" | wc -l) inputs, $found findings (exit $rc)"
  if ((rc != 0 || found != 0)); then
    status=1
    ls "$work/findings" >&2 || true
    grep -m5 -A20 'ERROR\|==ABORT\|fuzz_.*: ' "$log" >&2 || tail -20 "$log" >&2
  fi
done
exit $status
