#!/usr/bin/env bash
# wrk_render.sh HANDPOSE DB [SECONDS] - load benchmark of `handpose serve` (builds nothing).
# For each variant of the decoded-component cache (the default 4096 entries, one holding every
# entry of a 130-view database, a small one): starts the server on an ephemeral port, measures
# the time from process start to the first 200 on /healthz and on a /render, then runs wrk
# (2 threads, 64 connections, SECONDS, default 30) on GET /render of random valid poses and
# prints requests/s, p50, p99, errors and resident memory before and after the load.
# The pose list (valid poses only: the server's own 200/422 decides) is made once per run.
# Goal (issue 4): >= 5,000 requests/s with p99 <= 20 ms and zero errors on a 2-core machine.
set -u
hp=${1:?usage: wrk_render.sh HANDPOSE DB [SECONDS]}
db=${2:?usage: wrk_render.sh HANDPOSE DB [SECONDS]}
secs=${3:-30}
variants=${HP_WRK_VARIANTS:-"4096 8192 256"}
here=$(cd "$(dirname "$0")" && pwd)
command -v wrk >/dev/null || { echo "wrk_render: wrk is not installed (Debian package wrk)" >&2; exit 1; }
dir=$(mktemp -d)
pid=
trap '[[ -n $pid ]] && kill -9 $pid 2>/dev/null; [[ -n ${HP_WRK_KEEP:-} ]] || rm -rf "$dir"' EXIT

name=wrk_render
# shellcheck source=wrk_lib.sh
. "$here/wrk_lib.sh"
machine_line
first=1
for cache in $variants; do
    start --cache "$cache"
    if ((first)); then
        make_poses
        stop
        start --cache "$cache" # the figures below come from a fresh process
        first=0
    fi
    rss0=$(rss_kb $pid)
    wrk -t2 -c64 -d"${secs}s" --timeout 5s -s "$here/wrk_render.lua" "$url" -- "$dir/poses" >"$dir/wrk" 2>&1
    rss1=$(rss_kb $pid)
    res=$(grep '^RESULT' "$dir/wrk") || { echo "wrk_render: wrk failed: $(cat "$dir/wrk")" >&2; exit 1; }
    hits=$(curl -s "$url/metrics" | grep -i 'cache_hits' | grep -v '^#' | head -1)
    stop
    cp "$dir/log" "$dir/log.$cache"
    echo "cache $cache: first /healthz ${t_health_ms} ms, first /render ${t_render_ms} ms after start;" \
        "${res#RESULT }; RSS ${rss0} kB before, ${rss1} kB after; ${hits:-no cache metric}"
done
