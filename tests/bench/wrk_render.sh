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

now_us() { echo $(($(date +%s%N) / 1000)); }
rss_kb() { sed -n 's/^VmRSS:[[:space:]]*\([0-9]*\).*/\1/p' "/proc/$1/status"; }

# start CACHE: starts the server, sets pid, url, t_health_ms, t_render_ms.
start() {
    local t0 port first
    t0=$(now_us)
    "$hp" serve --db "$db" --listen 127.0.0.1:0 --threads 2 --cache "$1" 2>"$dir/log" &
    pid=$!
    until port=$(sed -n 's/.*(port \([0-9]*\)).*/\1/p' "$dir/log" | head -1) && [[ -n $port ]]; do
        kill -0 $pid 2>/dev/null || { echo "wrk_render: server died: $(cat "$dir/log")" >&2; exit 1; }
        sleep 0.005
    done
    url=http://127.0.0.1:$port
    until [[ $(curl -s -o /dev/null -w '%{http_code}' "$url/healthz") == 200 ]]; do sleep 0.005; done
    t_health_ms=$((($(now_us) - t0) / 1000))
    first=${first_pose:-view=0&thumb=0&index=0&middle=0&ring=0&pinky=0}
    [[ $(curl -s -o /dev/null -w '%{http_code}' "$url/render?$first") == 200 ]] ||
        { echo "wrk_render: /render?$first failed" >&2; exit 1; }
    t_render_ms=$((($(now_us) - t0) / 1000))
}

stop() {
    kill -TERM $pid
    wait $pid
    local rc=$?
    pid=
    ((rc == 0)) || echo "wrk_render: server exited $rc" >&2
}

# Valid poses: 3000 random candidates (fixed seed), kept when the server answers 200.
make_poses() {
    local nviews args=() i q
    nviews=$(curl -s "$url/healthz" | sed -n 's/.*"views": \([0-9]*\).*/\1/p')
    RANDOM=4
    for i in $(seq 3000); do
        q="view=$((RANDOM % nviews))&roll=$((RANDOM % 360))&thumb=$((RANDOM % 7))&index=$((RANDOM % 9))&middle=$((RANDOM % 8))&ring=$((RANDOM % 9))&pinky=$((RANDOM % 9))"
        echo "$q" >>"$dir/candidates"
        args+=(-o /dev/null "$url/render?$q")
        if ((${#args[@]} >= 600)); then
            curl -s -w '%{http_code} %{url_effective}\n' "${args[@]}" >>"$dir/answers"
            args=()
        fi
    done
    ((${#args[@]})) && curl -s -w '%{http_code} %{url_effective}\n' "${args[@]}" >>"$dir/answers"
    sed -n 's/^200 [^?]*?//p' "$dir/answers" >"$dir/poses"
    echo "poses: $(wc -l <"$dir/poses") valid of 3000 random candidates ($(grep -c '^422 ' "$dir/answers") impossible)"
}

echo "wrk_render: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')," \
    "load average $(cut -d' ' -f1-3 /proc/loadavg), database $db ($(stat -c %s "$db") bytes)"
first=1
for cache in $variants; do
    start "$cache"
    if ((first)); then
        make_poses
        stop
        start "$cache" # the figures below come from a fresh process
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
