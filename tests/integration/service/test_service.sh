#!/usr/bin/env bash
# test_service.sh HANDPOSE - the real `handpose serve` on an ephemeral port under hostile and
# heavy use. A table of requests with their expected status and error fragment (404, 405 with
# Allow, 413 over --max-body, 400 for every pose parameter at and beyond its bounds, 422, traversal
# paths on the static files) with /healthz checked after every row; the pose rows' at-bound
# statuses come from the CLI (exit 0 -> 200, impossible -> 422). Then slow clients cut by
# --timeout while others are served, several concurrent clients whose answers equal the CLI's
# byte for byte, /model and /views under load beside /render, and SIGTERM under load: in-flight
# requests finish intact, exit 0.
set -u
hp=$1
dir=$(mktemp -d)
pid=
trap '[[ -n $pid ]] && kill -9 $pid 2>/dev/null; rm -rf "$dir"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*" >&2; }

"$hp" build --out "$dir/h.db" --views 4 >/dev/null 2>&1 || { echo "build failed" >&2; exit 1; }
mkdir -p "$dir/web/sub"
echo '<!doctype html><title>handpose</title>' >"$dir/web/index.html"
echo 'body { color: red }' >"$dir/web/style.css"
echo 'console.log(1);' >"$dir/web/sub/app.js"
echo 'SECRET-OUTSIDE-WEB' >"$dir/secret.txt"
echo 'SECRET-HIDDEN' >"$dir/web/.hidden"
ln -s ../secret.txt "$dir/web/link.txt"

# start_server LOG [extra options]: starts serve, sets pid and url.
start_server() {
    local log=$1
    shift
    "$hp" serve --db "$dir/h.db" --listen 127.0.0.1:0 --web "$dir/web" "$@" 2>"$log" &
    pid=$!
    for _ in $(seq 100); do grep -q 'port [0-9]' "$log" && break; sleep 0.05; done
    local port
    port=$(sed -n 's/.*(port \([0-9]*\)).*/\1/p' "$log" | head -1)
    [[ -n $port ]] || { echo "no port in: $(cat "$log")" >&2; exit 1; }
    url=http://127.0.0.1:$port
    host_port=$port
}

alive() {
    kill -0 $pid 2>/dev/null &&
        [[ $(curl -s -m 5 -o /dev/null -w '%{http_code}' "$url/healthz") == 200 ]]
}

start_server "$dir/log" --threads 2 --max-body 1000 --timeout 2

# row EXPECTED_STATUS FRAGMENT CURL_ARGS... : one request; FRAGMENT must occur in the body
# (empty: no check); a 4xx expectation of "4xx" accepts any client error. The secret files must
# never appear. /healthz must answer afterwards.
row() {
    local want=$1 frag=$2
    shift 2
    local got
    got=$(curl -s -m 10 -o "$dir/body" -D "$dir/head" -w '%{http_code}' "$@")
    local okrow=1
    if [[ $want == 4xx ]]; then [[ $got == 4?? ]] || okrow=0; else [[ $got == "$want" ]] || okrow=0; fi
    [[ -n $frag ]] && ! grep -qF -- "$frag" "$dir/body" && okrow=0
    grep -q SECRET "$dir/body" && okrow=0
    if ((okrow)); then ok; else bad "row [$*]: want $want '$frag', got $got: $(head -c 300 "$dir/body")"; fi
    alive && ok || { bad "server not answering after [$*]"; exit 1; }
}

# Routes and methods.
row 404 '"not_found"' "$url/nowhere"
row 404 '"not_found"' "$url/render/extra"
row 405 '"method_not_allowed"' -X POST "$url/render"
grep -qi '^Allow: .*GET' "$dir/head" && ok || bad "405 without Allow: $(cat "$dir/head")"
row 405 '"method_not_allowed"' -X DELETE "$url/healthz"
grep -qi '^Allow: .*GET' "$dir/head" && ok || bad "405 DELETE without Allow"
row 405 '"method_not_allowed"' -X PUT --data x "$url/mesh"
row 200 '' -I "$url/healthz"
# Bodies over --max-body 1000 (declared and chunked); at the limit is fine.
head -c 1001 /dev/zero | tr '\0' a >"$dir/big"
head -c 1000 /dev/zero | tr '\0' a >"$dir/limit"
row 413 '"payload_too_large"' -X GET --data-binary @"$dir/big" "$url/healthz"
row 413 '"payload_too_large"' -X GET -H 'Transfer-Encoding: chunked' --data-binary @"$dir/big" "$url/healthz"
row 200 '"status": "ok"' -X GET -H 'Content-Type: application/octet-stream' --data-binary @"$dir/limit" "$url/healthz"
head -c 20000000 /dev/zero >"$dir/huge"
row 413 '"payload_too_large"' -X GET --data-binary @"$dir/huge" "$url/model"
row 413 '' -X GET -H 'Content-Length: 99999999999999999999999' "$url/healthz" # MHD's own page

# Pose parameters. The base pose (all settings 0) is valid; each row changes one field.
keys=(view roll thumb index middle ring pinky)
maxv=(3 360 6 8 7 8 8)
declare -A val=([view]=1 [roll]=0 [thumb]=0 [index]=0 [middle]=0 [ring]=0 [pinky]=0)
# query K V: the base pose with K=V (V "__none__" drops K; "__twice__" repeats it).
query() {
    local q= k
    for k in "${keys[@]}"; do
        if [[ $k == "$1" ]]; then
            case $2 in
            __none__) ;;
            __twice__) q+="&$k=${val[$k]}&$k=${val[$k]}" ;;
            *) q+="&$k=$2" ;;
            esac
        else
            q+="&$k=${val[$k]}"
        fi
    done
    echo "${q#&}"
}
# cli_status K V: the status the CLI's answer implies for the base pose with K=V.
cli_status() {
    local p= k
    for k in "${keys[@]}"; do p+=",$k=$([[ $k == "$1" ]] && echo "$2" || echo "${val[$k]}")"; done
    if "$hp" render --db "$dir/h.db" --pose "${p#,}" >/dev/null 2>"$dir/clierr"; then
        echo 200
    elif grep -q 'impossible' "$dir/clierr"; then echo 422; else echo 400; fi
}
for route in render mesh; do
    for i in "${!keys[@]}"; do
        k=${keys[$i]} hi=${maxv[$i]}
        lo=0
        [[ $k == roll ]] && lo=-360
        for v in "$lo" "$hi"; do
            # in range: a pose (200) or an impossible combination (422), never a parse error; the
            # CLI, which shares the parser, only tells which of the two
            want=$(cli_status "$k" "$v")
            [[ $want != 400 ]] && ok || bad "$k=$v is in range, yet refused: $(cat "$dir/clierr")"
            row "$want" '' "$url/$route?$(query "$k" "$v")"
        done
        for v in $((lo - 1)) $((hi + 1)) 99999999999999999999 abc '' 1.5x 0x1 '%20' '1%2Cview%3D0' \
            '0%00' '0%2C' 1e999 nan inf; do
            [[ $k == roll && ($v == 0x1) ]] && continue # a number for strtod, within range
            row 400 "$k" "$url/$route?$(query "$k" "$v")"
        done
        [[ $k == roll ]] && continue # roll is optional (default 0)
        row 400 "'$k' is given 2 times" "$url/$route?$(query "$k" __twice__)"
        row 400 "$k is required" "$url/$route?$(query "$k" __none__)"
    done
    row 400 "roll" "$url/$route?$(query roll __twice__)"
    row 200 '' "$url/$route?$(query roll __none__)"
    row 422 'index-middle' "$url/$route?view=0&thumb=0&index=2&middle=0&ring=0&pinky=0"
    row 400 'is required' "$url/$route"
    row 400 'view' "$url/$route?view"
done
row 400 'format' "$url/render?$(query view 0)&format=png"
row 400 'format' "$url/render?$(query view 0)&format=svg&format=json"
row 400 'parts' "$url/render?$(query view 0)&parts=wrist"
row 400 'parts' "$url/render?$(query view 0)&parts=palm,palm"
row 400 'parts' "$url/render?$(query view 0)&parts="
row 400 'parts' "$url/render?$(query view 0)&parts=palm&parts=index"
# a NUL byte would cut a text parameter short of what was sent
row 400 'NUL byte' "$url/render?$(query view 0)&format=json%00xx"
row 400 'NUL byte' "$url/render?$(query view 0)&parts=thumb%00zz&format=json"
row 200 '<svg' "$url/render?$(query view 0)&unknown=1"
row 200 '"polygons"' "$url/render?$(query view 0)&parts=palm,index&format=json"

# Static files: content types, and no way out of the folder.
row 200 '<!doctype html>' "$url/"
grep -qi '^Content-Type: text/html' "$dir/head" && ok || bad "index content type"
row 200 'color: red' "$url/style.css"
grep -qi '^Content-Type: text/css' "$dir/head" && ok || bad "css content type"
row 200 'console.log' "$url/sub/app.js"
grep -qi '^Content-Type: .*javascript' "$dir/head" && ok || bad "js content type"
row 200 'console.log' "$url/sub/../sub/app.js"
for p in '/../secret.txt' '/%2e%2e/secret.txt' '/..%2fsecret.txt' '/%2e%2e%2fsecret.txt' \
    '/sub/../../secret.txt' '/sub/%2e%2e/%2e%2e/secret.txt' '//etc/passwd' '/%2fetc%2fpasswd' \
    '/..%5csecret.txt' '/..\secret.txt' '/index.html%00.txt' '/link.txt' '/.hidden' \
    '/sub/.%2e/.%2e/secret.txt' '/%252e%252e/secret.txt' '/....//secret.txt' "/$dir/secret.txt" \
    '/sub/'; do
    row 4xx '"error"' --path-as-is "$url$p"
done
# a directory without its '/' is sent there (here to a 404: this one has no index.html)
row 301 "path ends with '/'" "$url/sub"
grep -qi '^Location: /sub/' "$dir/head" && ok || bad "directory redirect: $(cat "$dir/head")"
row 4xx '' --path-as-is "$url/$(head -c 20000 /dev/zero | tr '\0' a)"

# Slow clients: one header byte every 0.25 s never finishes a request; --timeout 2 must cut it.
# slow_client MODE prints the seconds until the server closed the connection (99 = never).
slow_client() {
    (
        trap '' PIPE
        exec 3<>"/dev/tcp/127.0.0.1/$host_port" || exit 1
        t0=$(date +%s.%N)
        [[ $1 == trickle ]] && printf 'GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: ' >&3
        for _ in $(seq 48); do
            read -r -t 0.25 -u 3 _ # EOF (or data) ends the wait early
            rc=$?
            if ((rc > 0 && rc <= 128)); then
                echo "$(date +%s.%N) - $t0" | bc
                exit 0
            fi
            [[ $1 == trickle ]] && { printf a >&3 || { echo "$(date +%s.%N) - $t0" | bc; exit 0; }; }
        done
        echo 99
    ) 2>/dev/null
}
jobs_=()
for i in $(seq 8); do
    slow_client trickle >"$dir/slow.$i" &
    jobs_+=($!)
done
slow_client idle >"$dir/slow.idle" &
jobs_+=($!)
sleep 0.5
# Each answer must come well before the 2 s cut: a worker held by a slow client would wait for it.
for _ in $(seq 10); do
    t=$(curl -s -m 5 -o /dev/null -w '%{http_code} %{time_total}' "$url/healthz")
    [[ ${t% *} == 200 ]] && (($(echo "${t#* } < 1.5" | bc))) && ok || bad "/healthz beside slow clients: $t"
done
wait "${jobs_[@]}"
for f in "$dir"/slow.*; do
    s=$(cat "$f")
    [[ -n $s ]] && (($(echo "$s >= 1.5 && $s <= 9" | bc))) && ok || bad "slow client $f cut after '$s' s (timeout 2)"
done
alive && ok || bad "not answering after slow clients"

# Concurrent clients against the CLI: poses chosen with a fixed seed among the valid ones.
RANDOM=7
poses=()
while ((${#poses[@]} < 10)); do
    p="view=$((RANDOM % 4)),roll=$((RANDOM % 721 - 360)),thumb=$((RANDOM % 7)),index=$((RANDOM % 9)),middle=$((RANDOM % 8)),ring=$((RANDOM % 9)),pinky=$((RANDOM % 9))"
    "$hp" render --db "$dir/h.db" --pose "$p" --format svg -o "$dir/cli.svg.${#poses[@]}" 2>/dev/null || continue
    "$hp" mesh --db "$dir/h.db" --pose "$p" -o "$dir/cli.obj.${#poses[@]}" || bad "mesh CLI on $p"
    poses+=("$p")
done
client() { # client N: every pose as SVG and OBJ, several on one keep-alive connection
    local args=() j
    for j in "${!poses[@]}"; do
        q=${poses[$j]//,/\&}
        args+=(-o "$dir/c$1.svg.$j" "$url/render?$q" -o "$dir/c$1.obj.$j" "$url/mesh?$q")
    done
    curl -s -m 60 "${args[@]}"
}
jobs_=()
for c in $(seq 6); do
    client "$c" &
    jobs_+=($!)
done
wait "${jobs_[@]}"
for c in $(seq 6); do
    for j in "${!poses[@]}"; do
        cmp -s "$dir/c$c.svg.$j" "$dir/cli.svg.$j" && cmp -s "$dir/c$c.obj.$j" "$dir/cli.obj.$j" && ok ||
            bad "client $c pose ${poses[$j]} differs from the CLI"
    done
done
alive && ok || bad "not answering after the concurrent clients"
grep -q 'AddressSanitizer\|runtime error' "$dir/log" && bad "sanitizer report: $(grep -m3 'runtime error\|Sanitizer' "$dir/log")"
kill -TERM $pid
wait $pid
rc=$?
pid=
[[ $rc == 0 ]] && ok || bad "exit $rc after SIGTERM"

# /model and /views read the database beside renders, over the one SQLite connection the
# workers share. On a fresh service, 8 s of wrk on /model and on /render at once, then 3 s on
# /views and /render (when /model read it unlocked, that hung or crashed the service within seconds);
# every answer a 200, the service alive and its answers unchanged after.
start_server "$dir/log3" --threads 2
curl -s -m 10 -o "$dir/model.ref" "$url/model" && curl -s -m 10 -o "$dir/views.ref" "$url/views" || bad "reference /model"
q=${poses[0]//,/\&}
for f in model views; do
    secs=$([[ $f == model ]] && echo 8 || echo 3)
    wrk -t1 -c4 -d${secs}s --timeout 2s "$url/$f" >"$dir/wrk.$f" 2>&1 &
    w=$!
    wrk -t1 -c4 -d${secs}s --timeout 2s "$url/render?$q" >"$dir/wrk.render.$f" 2>&1
    wait $w
    for g in "$f" "render.$f"; do
        n=$(sed -n 's/^ *\([0-9]*\) requests in.*/\1/p' "$dir/wrk.$g")
        [[ ${n:-0} -gt 10 ]] && ! grep -q 'Non-2xx\|Socket errors' "$dir/wrk.$g" && ok ||
            bad "wrk $g: $(tr '\n' ' ' <"$dir/wrk.$g")"
    done
done
alive && ok || bad "not answering after /model and /views beside /render"
curl -s -m 10 "$url/model" | cmp -s - "$dir/model.ref" && curl -s -m 10 "$url/views" | cmp -s - "$dir/views.ref" && ok ||
    bad "/model or /views changed after the load"
kill -TERM $pid
for _ in $(seq 100); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
kill -9 $pid 2>/dev/null && bad "no exit within 10 s of SIGTERM after /model beside /render"
wait $pid
pid=

# SIGTERM under load: 8 clients loop over the poses; every 200 must be complete and equal the
# CLI's; other answers may only be 503 (draining) or refused connections (000); exit 0.
start_server "$dir/log2" --threads 2
loader() {
    local n=0 j code
    while [[ ! -e $dir/stop ]]; do
        j=$((n % ${#poses[@]}))
        q=${poses[$j]//,/\&}
        code=$(curl -s -m 20 -o "$dir/l$1.$n" -w '%{http_code}' "$url/mesh?$q")
        echo "$code $j" >>"$dir/l$1.codes"
        [[ $code == 000 ]] && break
        if [[ $code == 200 ]]; then
            cmp -s "$dir/l$1.$n" "$dir/cli.obj.$j" || echo "torn $n" >>"$dir/l$1.codes"
        fi
        rm -f "$dir/l$1.$n"
        n=$((n + 1))
    done
}
jobs_=()
for c in $(seq 8); do
    loader "$c" &
    jobs_+=($!)
done
# SIGTERM once the load is established (a loaded machine may need a while for 8 answers).
for _ in $(seq 600); do
    (($(cat "$dir"/l*.codes 2>/dev/null | grep -c '^200 ') >= 8)) && break
    sleep 0.1
done
kill -TERM $pid
wait $pid
rc=$?
pid=
touch "$dir/stop"
wait "${jobs_[@]}"
[[ $rc == 0 ]] && ok || bad "exit $rc after SIGTERM under load"
cat "$dir"/l*.codes >"$dir/codes"
n200=$(grep -c '^200 ' "$dir/codes")
((n200 >= 8)) && ok || bad "only $n200 answers before the shutdown"
grep -q '^torn' "$dir/codes" && bad "a 200 answer differs from the CLI during shutdown" || ok
other=$(grep -v '^200 \|^503 \|^000 ' "$dir/codes" | head -3)
[[ -z $other ]] && ok || bad "unexpected answers during shutdown: $other"
grep -q 'AddressSanitizer\|runtime error' "$dir/log2" && bad "sanitizer report in the shutdown run"
echo "test_service: $pass passed, $fail failed ($n200 answers before the shutdown)"
[[ $fail == 0 ]]
