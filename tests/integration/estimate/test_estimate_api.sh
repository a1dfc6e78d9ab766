#!/usr/bin/env bash
# test_estimate_api.sh HANDPOSE - image to pose end to end: `handpose estimate` and POST /estimate
# (raw PNG, raw JPEG, multipart) answer the same JSON but for the timings; both strategies; the
# answer for a database pose drawn orthographically names that pose; a large JPEG decoded at
# reduced scale and counted so in the decode gate; GET /sample with its truth
# header and as JSON; and the error rows: empty body, text as image/png, wrong content type, a
# PNG header claiming 100000 x 100000 pixels, a truncated PNG, no hand, multipart without the
# field, bad k/budget/strategy, a budget above the service's maximum (and a maximum below the
# default budget, which then is the default). The server answers /healthz after every row.
set -u
hp=$1
fx=$(dirname "$0")/../../fixtures/vision
dir=$(mktemp -d)
pid=
trap '[[ -n $pid ]] && kill $pid 2>/dev/null; rm -rf "$dir"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*" >&2; }
# the 130 views (synth draws them), a tree over two of them and every 20th combination
"$hp" build --out "$dir/h.db" --index-views 2 --index-stride 20 >/dev/null 2>&1 || bad build
"$hp" serve --db "$dir/h.db" --listen 127.0.0.1:0 --threads 2 --max-budget 5000 2>"$dir/log" &
pid=$!
for _ in $(seq 100); do grep -q 'port [0-9]' "$dir/log" && break; sleep 0.1; done
port=$(sed -n 's/.*(port \([0-9]*\)).*/\1/p' "$dir/log" | head -1)
[[ -n $port ]] && ok || bad "no port in: $(cat "$dir/log")"
url=http://127.0.0.1:$port
notime() { sed 's/"timings_ms":{[^}]*}/T/' "$1" | tr -d '\n'; }
post() { # post TYPE FILE QUERY -> "status"
  curl -s -o "$dir/body" -w '%{http_code}' -H "Content-Type: $1" --data-binary "@$2" "$url/estimate$3"
}
alive() { [[ $(curl -s -o /dev/null -w '%{http_code}' "$url/healthz") == 200 ]] || bad "not alive after $1"; }

# a pose of this database drawn without perspective, clutter or noise
"$hp" synth --pose view=1,roll=30,thumb=0,index=3,middle=3,ring=3,pinky=3 --orthographic \
  --no-clutter -o "$dir/q.png" >"$dir/truth.json" 2>/dev/null || bad synth
"$hp" synth --random 7 --jpeg 85 -o "$dir/r.jpg" >/dev/null 2>&1 || bad "synth jpeg"
"$hp" estimate --db "$dir/h.db" "$dir/q.png" >"$dir/cli.json" 2>"$dir/cli.err" && ok || bad "cli: $(cat "$dir/cli.err")"
# the answer is the truth's nearest database pose (view and every setting), the roll within 1 degree
want=$(sed -n 's/.*"nearest":{"view":\([0-9]*\),"view_angle_deg":[^,]*,"thumb":\([0-9]*\),"index":\([0-9]*\),"middle":\([0-9]*\),"ring":\([0-9]*\),"pinky":\([0-9]*\)[,}].*/\1 \2 \3 \4 \5 \6/p' "$dir/truth.json")
got=$(sed -n 's/^{"pose":{"view":\([0-9]*\),"roll":\([-0-9.e+]*\),"direction":\[[^]]*\],"thumb":\([0-9]*\),"index":\([0-9]*\),"middle":\([0-9]*\),"ring":\([0-9]*\),"pinky":\([0-9]*\)}.*/\1 \3 \4 \5 \6 \7 \2/p' "$dir/cli.json")
[[ $want == "1 0 3 3 3 3" && ${got% *} == "$want" ]] && awk -v r="${got##* }" 'BEGIN { exit !(r > 29 && r < 31) }' && ok || bad "cli pose '$got', truth '$want': $(head -c 200 "$dir/cli.json")"
grep -q '"parts_found":\["palm"' "$dir/cli.json" && grep -q '"renders":[1-9]' "$dir/cli.json" && ok || bad "cli fields"
for f in candidates joints distance segmentation overlay timings_ms exact strategy; do
  grep -q "\"$f\":" "$dir/cli.json" || bad "cli lacks $f"
done

[[ $(post image/png "$dir/q.png" "") == 200 ]] && ok || bad "raw png: $(cat "$dir/body")"
cmp -s <(notime "$dir/body") <(notime "$dir/cli.json") && ok || bad "http and cli answers differ"
curl -s -o "$dir/body" -w '%{http_code}' -F "image=@$dir/q.png;type=image/png" "$url/estimate" >"$dir/code"
[[ $(cat "$dir/code") == 200 ]] && cmp -s <(notime "$dir/body") <(notime "$dir/cli.json") && ok || bad "multipart"
[[ $(post image/jpeg "$dir/r.jpg" "?k=3&budget=200&strategy=greedy") == 200 ]] && ok || bad "jpeg greedy: $(cat "$dir/body")"
grep -q '"strategy":"greedy"' "$dir/body" && [[ $(grep -o '"distance":' "$dir/body" | wc -l) == 4 ]] && ok || bad "k=3 candidates"
"$hp" estimate --db "$dir/h.db" --k 3 --budget 200 --strategy greedy "$dir/r.jpg" >"$dir/cli2.json" 2>/dev/null
cmp -s <(notime "$dir/body") <(notime "$dir/cli2.json") && ok || bad "greedy http and cli differ"
alive "good requests"
# a JPEG larger than the work size decodes at reduced scale, 2048 px at 1/2, and the gate counts
# it at that size: 1024 x 1024 is the peak so far (every earlier upload was smaller)
"$hp" synth --random 8 --size 2048 --jpeg 90 -o "$dir/big.jpg" >/dev/null 2>&1 || bad "synth 2048"
[[ $(post image/jpeg "$dir/big.jpg" "") == 200 ]] && grep -q '"width":2048,"height":2048' "$dir/body" && ok || bad "2048 px jpeg: $(head -c 300 "$dir/body")"
peak=$(curl -s "$url/metrics" | sed -n 's/^image_decode_pixels_peak \([0-9.e+]*\)$/\1/p')
awk -v p="$peak" 'BEGIN { exit !(p == 1048576) }' && ok || bad "decode peak after a 2048 px JPEG: '$peak'"

# sample
[[ $(curl -s -D "$dir/h" -o "$dir/s.png" -w '%{http_code} %{content_type}' "$url/sample?seed=11") == "200 image/png" ]] && ok || bad sample
grep -qi '^x-handpose-truth: {"seed":11,' "$dir/h" && ok || bad "sample truth header"
[[ $(curl -s -o "$dir/body" -w '%{http_code}' "$url/sample?seed=11&format=json") == 200 ]] && grep -q '"image":"data:image/png;base64,iVBOR' "$dir/body" && ok || bad "sample json"
[[ $(curl -s -o "$dir/body" -w '%{http_code}' "$url/sample?seed=x") == 400 ]] && ok || bad "sample seed"
[[ $(curl -s -o "$dir/body" -w '%{http_code}' "$url/sample?seed=1&format=json%00zz") == 400 ]] && ok || bad "sample format with a NUL byte"
alive sample

# errors: status, code
row() { # row STATUS CODE TYPE FILE QUERY
  local got
  got=$(post "$3" "$4" "$5")
  [[ $got == "$1" ]] && grep -q "\"code\":\"$2\"" "$dir/body" && ok || bad "row $*: $got $(cat "$dir/body")"
  alive "row $*"
}
: >"$dir/empty"
printf 'hello, not an image\n' >"$dir/text"
head -c 300 "$dir/q.png" >"$dir/trunc.png"
printf '\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR\x00\x01\x86\xa0\x00\x01\x86\xa0\x08\x02\x00\x00\x00\x00\x00\x00\x00' >"$dir/huge.png"
row 400 missing_image image/png "$dir/empty" ""
row 415 unsupported_media_type image/png "$dir/text" ""
row 415 unsupported_media_type text/plain "$dir/text" ""
row 413 too_large image/png "$dir/huge.png" ""
row 422 bad_image image/png "$dir/trunc.png" ""
row 422 no_hand image/png "$fx/grey-96-pixels-square-without-a-glove.png" ""
row 400 bad_parameter image/png "$dir/q.png" "?k=0"
row 400 bad_parameter image/png "$dir/q.png" "?k=17"
row 400 bad_parameter image/png "$dir/q.png" "?budget=-1"
row 400 bad_parameter image/png "$dir/q.png" "?budget=99999999999"
# the service's --max-budget bounds a query's budget: at it answers, above it is refused
row 400 bad_parameter image/png "$dir/q.png" "?budget=5001"
grep -q "budget' must be an integer in \[1, 5000\]" "$dir/body" && ok || bad "max budget message: $(cat "$dir/body")"
[[ $(post image/png "$dir/q.png" "?budget=5000") == 200 ]] && grep -q '"budget":5000' "$dir/body" && ok || bad "budget at the maximum: $(head -c 300 "$dir/body")"
row 400 bad_parameter image/png "$dir/q.png" "?strategy=fast"
row 400 bad_parameter image/png "$dir/q.png" "?k=2&k=3"
# digits only, as the pose parameters: no sign, blank or tail hidden behind a NUL byte
row 400 bad_parameter image/png "$dir/q.png" "?k=%2B5"
row 400 bad_parameter image/png "$dir/q.png" "?k=%205"
row 400 bad_parameter image/png "$dir/q.png" "?budget=300%00junk"
row 400 bad_parameter image/png "$dir/q.png" "?strategy=greedy%00junk"
# four at once of a 171-byte file that declares 40 MP (a progressive CMYK JPEG, cut after its
# header): each would hold about 490 MB while decoding, so the decode gate lets one in at a time,
# and one that waits more than 5 s for its turn (a slow, sanitised build) is told to come back
big=$fx/progressive-cmyk-jpeg-of-171-bytes-declaring-40-megapixels.jpg
for i in 1 2 3 4; do
  curl -s -D "$dir/bighead$i" -o "$dir/big$i" -w '%{http_code}' -H "Content-Type: image/jpeg" --data-binary "@$big" "$url/estimate" >"$dir/bigcode$i" &
done
wait $(jobs -p | grep -v "^$pid$")
decoded=0
for i in 1 2 3 4; do
  case $(cat "$dir/bigcode$i") in
  422) decoded=$((decoded + 1)) && ok ;;
  503) grep -q '"code":"busy"' "$dir/big$i" && grep -qi '^retry-after: 2' "$dir/bighead$i" && ok || bad "40 MP file $i: 503 without busy and Retry-After" ;;
  *) bad "40 MP file $i: $(cat "$dir/bigcode$i") $(cat "$dir/big$i")" ;;
  esac
done
((decoded >= 1)) && ok || bad "no 40 MP file was decoded"
peak=$(curl -s "$url/metrics" | sed -n 's/^image_decode_pixels_peak \([0-9.e+]*\)$/\1/p')
awk -v p="$peak" 'BEGIN { exit !(p >= 39000000 && p <= 48000000) }' && ok || bad "decode peak: '$peak' pixels"
alive "four 40 MP files at once"
curl -s -o "$dir/body" -w '%{http_code}' -F "other=@$dir/q.png" "$url/estimate" >"$dir/code"
[[ $(cat "$dir/code") == 400 ]] && grep -q missing_image "$dir/body" && ok || bad "multipart without image"
[[ $(curl -s -o /dev/null -w '%{http_code}' "$url/estimate") == 405 ]] && ok || bad "GET /estimate"
"$hp" estimate --db "$dir/h.db" "$dir/text" >/dev/null 2>"$dir/err"
[[ $? == 2 ]] && grep -q 'PNG, or an 8-bit baseline or progressive JPEG' "$dir/err" && ok || bad "cli text exit"
"$hp" estimate --db "$dir/h.db" "$fx/grey-96-pixels-square-without-a-glove.png" >/dev/null 2>"$dir/err"
[[ $? == 2 ]] && grep -q 'no hand found' "$dir/err" && ok || bad "cli no hand: $(cat "$dir/err")"
"$hp" estimate --db "$dir/h.db" --k 0 "$dir/q.png" >/dev/null 2>&1
[[ $? == 2 ]] && ok || bad "cli k=0"
"$hp" estimate --db "$dir/none.db" "$dir/q.png" >/dev/null 2>"$dir/err"
[[ $? == 1 ]] && grep -q 'handpose build' "$dir/err" && ok || bad "cli missing db"
kill -TERM $pid
wait $pid
[[ $? == 0 ]] && ok || bad "exit status after SIGTERM"
pid=
# a --max-budget below the default budget (300) is the default as well
"$hp" serve --db "$dir/h.db" --listen 127.0.0.1:0 --threads 1 --max-budget 100 2>"$dir/log2" &
pid=$!
for _ in $(seq 100); do grep -q 'port [0-9]' "$dir/log2" && break; sleep 0.1; done
url=http://127.0.0.1:$(sed -n 's/.*(port \([0-9]*\)).*/\1/p' "$dir/log2" | head -1)
[[ $(post image/png "$dir/q.png" "") == 200 ]] && grep -q '"budget":100,' "$dir/body" && ok || bad "capped default budget: $(head -c 300 "$dir/body")"
kill -TERM $pid
wait $pid
pid=
# --decode-wait 0: while one 40 MP file decodes, the others are told at once to come back
"$hp" serve --db "$dir/h.db" --listen 127.0.0.1:0 --threads 4 --decode-wait 0 2>"$dir/log4" &
pid=$!
for _ in $(seq 100); do grep -q 'port [0-9]' "$dir/log4" && break; sleep 0.1; done
url=http://127.0.0.1:$(sed -n 's/.*(port \([0-9]*\)).*/\1/p' "$dir/log4" | head -1)
for i in 1 2 3 4; do
  curl -s -D "$dir/bighead$i" -o "$dir/big$i" -w '%{http_code}' -H "Content-Type: image/jpeg" --data-binary "@$big" "$url/estimate" >"$dir/bigcode$i" &
done
wait $(jobs -p | grep -v "^$pid$")
codes=$(for i in 1 2 3 4; do cat "$dir/bigcode$i"; echo; done | sort | tr '\n' ' ')
[[ $codes == "422 "*"503 " ]] && ok || bad "--decode-wait 0, four 40 MP files: $codes"
for i in 1 2 3 4; do
  [[ $(cat "$dir/bigcode$i") != 503 ]] || { grep -q '"code":"busy"' "$dir/big$i" && grep -qi '^retry-after: 2' "$dir/bighead$i"; } && ok || bad "503 $i without busy and Retry-After"
done
kill -TERM $pid
wait $pid
pid=
# without --max-budget the cap is 20000, or --budget when that is larger
for args in "" "--budget 30000"; do
  # shellcheck disable=SC2086
  "$hp" serve --db "$dir/h.db" --listen 127.0.0.1:0 --threads 1 $args 2>"$dir/log3" &
  pid=$!
  for _ in $(seq 100); do grep -q 'port [0-9]' "$dir/log3" && break; sleep 0.1; done
  url=http://127.0.0.1:$(sed -n 's/.*(port \([0-9]*\)).*/\1/p' "$dir/log3" | head -1)
  cap=$([[ -z $args ]] && echo 20000 || echo 30000)
  row 400 bad_parameter image/png "$dir/q.png" "?budget=$((cap + 1))"
  grep -q "budget' must be an integer in \[1, $cap\]" "$dir/body" && ok || bad "default cap ($args): $(cat "$dir/body")"
  kill -TERM $pid
  wait $pid
  pid=
done
echo "estimate_api: $pass passed, $fail failed"
[[ $fail == 0 ]]
