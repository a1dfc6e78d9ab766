# wrk_lib.sh - helpers the wrk load scripts source: start and stop `handpose serve` on an
# ephemeral port, resident memory, and a list of valid poses for GET /render.
# The sourcing script sets hp, db, dir (a scratch directory) and name (for messages).

now_us() { echo $(($(date +%s%N) / 1000)); }
rss_kb() { sed -n 's/^VmRSS:[[:space:]]*\([0-9]*\).*/\1/p' "/proc/$1/status"; }

# start ARGS...: starts the server with extra ARGS, sets pid, url, t_health_ms, t_render_ms.
start() {
    local t0 port first
    t0=$(now_us)
    "$hp" serve --db "$db" --listen 127.0.0.1:0 --threads 2 "$@" 2>"$dir/log" &
    pid=$!
    until port=$(sed -n 's/.*(port \([0-9]*\)).*/\1/p' "$dir/log" | head -1) && [[ -n $port ]]; do
        kill -0 $pid 2>/dev/null || { echo "$name: server died: $(cat "$dir/log")" >&2; exit 1; }
        sleep 0.005
    done
    url=http://127.0.0.1:$port
    until [[ $(curl -s -o /dev/null -w '%{http_code}' "$url/healthz") == 200 ]]; do sleep 0.005; done
    t_health_ms=$((($(now_us) - t0) / 1000))
    first=${first_pose:-view=0&thumb=0&index=0&middle=0&ring=0&pinky=0}
    [[ $(curl -s -o /dev/null -w '%{http_code}' "$url/render?$first") == 200 ]] ||
        { echo "$name: /render?$first failed" >&2; exit 1; }
    t_render_ms=$((($(now_us) - t0) / 1000))
}

stop() {
    kill -TERM $pid
    wait $pid
    local rc=$?
    pid=
    ((rc == 0)) || { echo "$name: server exited $rc" >&2; return 1; }
}

# Valid poses into $dir/poses: 3000 random candidates (fixed seed), kept when the server
# answers 200 (422 = an impossible finger combination).
make_poses() {
    local nviews args=() i q
    nviews=$(curl -s "$url/healthz" | sed -n 's/.*"views": \([0-9]*\).*/\1/p')
    RANDOM=4
    for i in $(seq 3000); do
        q="view=$((RANDOM % nviews))&roll=$((RANDOM % 360))&thumb=$((RANDOM % 7))&index=$((RANDOM % 9))&middle=$((RANDOM % 8))&ring=$((RANDOM % 9))&pinky=$((RANDOM % 9))"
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

machine_line() {
    echo "$name: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')," \
        "load average $(cut -d' ' -f1-3 /proc/loadavg), database $db ($(stat -c %s "$db") bytes)"
}
