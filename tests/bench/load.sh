#!/usr/bin/env bash
# load.sh HANDPOSE DB [SECONDS] - sustained load on `handpose serve` with its defaults (builds
# nothing): wrk with 2 threads and 64 connections for SECONDS (default 60) on GET /render of
# random valid poses, then on POST /estimate of 32 synthetic photos from GET /sample. Each
# endpoint first gets a warm-up of SECONDS / 6 so that caches fill; resident memory is read
# after the warm-up and after the measured run, and must not grow by more than 10% (a leak or
# an unbounded cache would). Also fails on any wrk error or non-2xx answer.
# DB needs the vantage-point tree (a default `handpose build`) for /estimate.
set -u
hp=${1:?usage: load.sh HANDPOSE DB [SECONDS]}
db=${2:?usage: load.sh HANDPOSE DB [SECONDS]}
secs=${3:-60}
here=$(cd "$(dirname "$0")" && pwd)
command -v wrk >/dev/null || { echo "load: wrk is not installed (Debian package wrk)" >&2; exit 1; }
dir=$(mktemp -d)
pid=
trap '[[ -n $pid ]] && kill -9 $pid 2>/dev/null; rm -rf "$dir"' EXIT
name=load
# shellcheck source=wrk_lib.sh
. "$here/wrk_lib.sh"

fail=0
# run LABEL LUA ARG: warm-up, RSS, measured run, RSS; prints one line and checks the goals.
run() {
    local label=$1 lua=$2 arg=$3 warm=$((secs / 6 > 1 ? secs / 6 : 1)) rss0 rss1 res errs
    wrk -t2 -c64 -d"${warm}s" --timeout 30s -s "$lua" "$url" -- "$arg" >"$dir/warm" 2>&1
    rss0=$(rss_kb $pid)
    wrk -t2 -c64 -d"${secs}s" --timeout 30s -s "$lua" "$url" -- "$arg" >"$dir/wrk" 2>&1
    rss1=$(rss_kb $pid)
    res=$(grep '^RESULT' "$dir/wrk") || { echo "load: wrk failed: $(cat "$dir/wrk")" >&2; exit 1; }
    errs=$(sed -n 's/.* errors=\([0-9]*\) .*/\1/p' <<<"$res")
    local growth=$(((rss1 - rss0) * 1000 / rss0))
    echo "$label: ${res#RESULT }; RSS ${rss0} kB after the warm-up, ${rss1} kB after ${secs} s" \
        "($((growth / 10)).$((growth < 0 ? -growth % 10 : growth % 10))%)"
    ((errs == 0)) || { echo "load: $label: $errs errors" >&2; fail=1; }
    ((growth <= 100 && growth >= -100)) || { echo "load: $label: RSS changed by more than 10%" >&2; fail=1; }
}

machine_line
start
make_poses
for seed in $(seq 32); do
    curl -s -o "$dir/sample$seed.png" "$url/sample?seed=$seed" || exit 1
    echo "$dir/sample$seed.png" >>"$dir/images"
done
run "GET /render" "$here/wrk_render.lua" "$dir/poses"
run "POST /estimate" "$here/wrk_estimate.lua" "$dir/images"
grep -c '"status":5' "$dir/log" >/dev/null && echo "load: 5xx logged: $(grep -c '"status":5' "$dir/log")"
stop || fail=1
exit $fail
