#!/usr/bin/env bash
# test_serve.sh HANDPOSE - the HTTP service end to end on an ephemeral port: /render as SVG and
# JSON (byte-identical to the CLI's JSON but for time_us), /mesh byte-identical to `handpose mesh`
# (errors the same as /render's), 400 (range, duplicate, missing), 422
# (colliding fingers named), 404, 405, /healthz, /model, /views, /metrics, a refusal to start on a
# missing database, and a clean exit 0 on SIGTERM.
set -u
hp=$1
dir=$(mktemp -d)
pid=
trap '[[ -n $pid ]] && kill $pid 2>/dev/null; rm -rf "$dir"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*" >&2; }
"$hp" build --out "$dir/h.db" --views 4 --no-index >/dev/null 2>&1 || bad build
"$hp" serve --db "$dir/none.db" --listen 127.0.0.1:0 >"$dir/no.log" 2>&1
[[ $? == 1 ]] && grep -q 'handpose build' "$dir/no.log" && ok || bad "missing database"
# served from a path of about 480 bytes: /healthz names it whole, in valid JSON
long=$dir/$(printf '%0200d' 0)/$(printf '%0250d' 0)
mkdir -p "$long" && cp "$dir/h.db" "$long/h.db"
"$hp" serve --db "$long/h.db" --listen 127.0.0.1:0 --threads 2 2>"$dir/log" &
pid=$!
for _ in $(seq 50); do grep -q 'port [0-9]' "$dir/log" && break; sleep 0.1; done
port=$(sed -n 's/.*(port \([0-9]*\)).*/\1/p' "$dir/log" | head -1)
[[ -n $port ]] && ok || bad "no port in: $(cat "$dir/log")"
url=http://127.0.0.1:$port
get() { curl -s -o "$dir/body" -w '%{http_code} %{content_type}' "$url$1"; }
pose='view=1&roll=15&thumb=0&index=0&middle=0&ring=0&pinky=0'
[[ $(get "/render?$pose") == "200 image/svg+xml" ]] && grep -q '<path' "$dir/body" && ok || bad svg
[[ $(get "/render?$pose&format=json") == "200 application/json" ]] && ok || bad json
sed 's/"time_us": [0-9]*/T/' "$dir/body" >"$dir/a"
"$hp" render --db "$dir/h.db" --pose "view=1,roll=15,thumb=0,index=0,middle=0,ring=0,pinky=0" | sed 's/"time_us": [0-9]*/T/' >"$dir/b"
cmp -s "$dir/a" "$dir/b" && ok || bad "json differs from the CLI"
[[ $(get "/render?$pose&parts=palm,index&format=json") == 200* ]] && ! grep -q '"thumb"' "$dir/body" && ok || bad parts
[[ $(get "/render?$pose&parts=thumb,index,middle,ring,pinky&format=json") == 200* ]] && ! grep -q '"palm"' "$dir/body" && ok || bad "fingers without the palm"
[[ $(get "/render?view=9&thumb=0&index=0&middle=0&ring=0&pinky=0") == 400* ]] && grep -q 'view must be an integer in \[0, 3\]' "$dir/body" && ok || bad range
[[ $(get "/render?$pose&thumb=1") == 400* ]] && grep -q "given 2 times" "$dir/body" && ok || bad duplicate
[[ $(get "/render?view=0") == 400* ]] && grep -q 'is required' "$dir/body" && ok || bad missing
[[ $(get "/render?view=0&thumb=0&index=2&middle=0&ring=0&pinky=0") == 422* ]] && grep -q 'index-middle' "$dir/body" && ok || bad impossible
[[ $(get "/render?$pose&format=png") == 400* ]] && ok || bad format
# a database built without the tree: /estimate answers with the greedy strategy, even if asked
"$hp" synth --random 5 --size 160 -o "$dir/q.png" >/dev/null 2>&1 || bad synth
for q in "" "?strategy=vptree"; do
  code=$(curl -s -o "$dir/body" -w '%{http_code}' -H 'Content-Type: image/png' --data-binary "@$dir/q.png" "$url/estimate$q")
  [[ $code == 200 ]] && grep -q '"strategy":"greedy"' "$dir/body" && ok || bad "estimate$q without a tree: $code $(head -c 200 "$dir/body")"
done
# /sample: JPEG, the size bounds, a bad format
[[ $(get "/sample?seed=3&format=jpeg") == "200 image/jpeg" ]] && [[ $(head -c 2 "$dir/body" | od -An -tx1 | tr -d ' ') == ffd8 ]] && ok || bad "sample jpeg"
for s in 32 1024; do [[ $(get "/sample?seed=3&size=$s") == "200 image/png" ]] && ok || bad "sample size $s"; done
for s in 31 1025 abc; do [[ $(get "/sample?seed=3&size=$s") == 400* ]] && grep -q '"bad_parameter"' "$dir/body" && ok || bad "sample size $s"; done
[[ $(get "/sample?seed=3&format=gif") == 400* ]] && grep -q 'png, jpeg or json' "$dir/body" && ok || bad "sample format"
[[ $(get "/mesh?$pose") == "200 model/obj" ]] && ok || bad "mesh status"
"$hp" mesh --db "$dir/h.db" --pose "view=1,roll=15,thumb=0,index=0,middle=0,ring=0,pinky=0" >"$dir/obj"
[[ -s "$dir/obj" ]] && cmp -s "$dir/body" "$dir/obj" && ok || bad "mesh differs from the CLI"
[[ $(get "/mesh?view=2&thumb=6&index=8&middle=7&ring=8&pinky=8") == "200 model/obj" ]] && grep -q '^g pinky' "$dir/body" && ok || bad "mesh last settings"
"$hp" mesh --db "$dir/h.db" --pose "view=2,thumb=6,index=8,middle=7,ring=8,pinky=8" | cmp -s - "$dir/body" && ok || bad "mesh last settings differ from the CLI"
for q in "view=9&thumb=0&index=0&middle=0&ring=0&pinky=0" "$pose&thumb=1" "view=0" \
    "view=0&thumb=0&index=2&middle=0&ring=0&pinky=0"; do
    get "/render?$q" >"$dir/rs"; cp "$dir/body" "$dir/rb"
    [[ $(get "/mesh?$q") == "$(cat "$dir/rs")" ]] && cmp -s "$dir/body" "$dir/rb" && ok || bad "mesh error differs from render for $q"
done
[[ $(get "/nowhere") == 404* ]] && grep -q '"error"' "$dir/body" && ok || bad 404
[[ $(curl -s -o /dev/null -w '%{http_code}' -X POST "$url/render") == 405 ]] && ok || bad 405
[[ $(get /healthz) == "200 application/json" ]] && grep -q '"status": "ok"' "$dir/body" && ok || bad healthz
grep -qF "\"database\": \"$long/h.db\"}" "$dir/body" && ok || bad "healthz with a long path: $(head -c 120 "$dir/body")"
[[ $(get /model) == 200* ]] && grep -q '"valid_combinations"' "$dir/body" && ok || bad model
[[ $(get /views) == 200* ]] && [[ $(grep -o '"index"' "$dir/body" | wc -l) == 4 ]] && ok || bad views
[[ $(get /metrics) == 200* ]] && grep -q '^renders_total [1-9]' "$dir/body" && ok || bad metrics
grep -q "^component_cache_hits [0-9]" "$dir/body" && grep -q "^component_cache_misses [1-9]" "$dir/body" && ok || bad "cache metrics"
kill -TERM $pid
wait $pid
rc=$?
pid=
[[ $rc == 0 ]] && ok || bad "exit $rc after SIGTERM"
echo "test_serve: $pass passed, $fail failed"
[[ $fail == 0 ]]
