#!/usr/bin/env bash
# test_db_faults.sh HANDPOSE CORRUPT_BLOB - database faults at the service: a missing file, a
# wrong format version, a truncated file and a foreign file refuse to start (exit 1, naming
# `handpose build`); stats of a database missing an entry it does not record says it is damaged;
# a corrupted blob starts with a warning, the poses needing it answer 500
# (logged), everything else keeps answering; 150 bad requests do not grow the resident memory
# by more than 10%.
set -u
hp=$1
corrupt=$2
dir=$(mktemp -d)
pid=
trap '[[ -n $pid ]] && kill $pid 2>/dev/null; rm -rf "$dir"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*" >&2; }
"$hp" build --out "$dir/h.db" --views 4 --index-stride 100 >/dev/null 2>&1 || bad build
refuse() { # refuse NAME FILE PATTERN
  "$hp" serve --db "$2" --listen 127.0.0.1:0 >"$dir/out" 2>&1
  local code=$?
  [[ $code == 1 ]] && grep -q "$3" "$dir/out" && grep -q 'handpose build' "$dir/out" && ok ||
    bad "$1: exit $code: $(cat "$dir/out")"
}
refuse missing "$dir/none.db" "No such file"
cp "$dir/h.db" "$dir/v.db"
printf '\x00\x00\x00\x07' | dd of="$dir/v.db" bs=1 seek=60 conv=notrunc 2>/dev/null
refuse version "$dir/v.db" "format 7"
head -c 100000 "$dir/h.db" >"$dir/t.db"
refuse truncated "$dir/t.db" "damaged"
printf 'not a database at all, just text\n%.0s' $(seq 10) >"$dir/x.db"
refuse foreign "$dir/x.db" "not a handpose database"

# an entry neither stored nor recorded as not preprocessed: stats says the database is damaged
cp "$dir/h.db" "$dir/d.db"
"$corrupt" "$dir/d.db" 1 2 3 delete || bad "corrupt tool (delete)"
"$hp" stats --db "$dir/d.db" >"$dir/out" 2>&1
code=$?
[[ $code == 1 ]] && grep -q 'a damaged database' "$dir/out" && ok || bad "stats of a database without an entry: exit $code: $(cat "$dir/out")"

cp "$dir/h.db" "$dir/c.db"
"$corrupt" "$dir/c.db" 1 2 3 || bad "corrupt tool"
"$hp" serve --db "$dir/c.db" --listen 127.0.0.1:0 --threads 2 2>"$dir/log" &
pid=$!
for _ in $(seq 100); do grep -q 'port [0-9]' "$dir/log" && break; sleep 0.1; done
port=$(sed -n 's/.*(port \([0-9]*\)).*/\1/p' "$dir/log" | head -1)
[[ -n $port ]] && ok || bad "no start with a damaged blob: $(cat "$dir/log")"
grep -q '1 damaged or missing components' "$dir/log" && ok || bad "no warning: $(cat "$dir/log")"
url=http://127.0.0.1:$port
code() { curl -s -o "$dir/body" -w '%{http_code}' "$url$1"; }
[[ $(code "/render?view=1&thumb=0&index=3&middle=3&ring=3&pinky=3") == 500 ]] &&
  grep -q '"code":"internal"' "$dir/body" && ok || bad "damaged pose: $(cat "$dir/body")"
grep -q 'checksum' "$dir/log" && ok || bad "the 500 is not logged"
[[ $(code "/render?view=1&thumb=0&index=4&middle=3&ring=3&pinky=3") == 200 ]] && ok || bad "other pose"
[[ $(code "/render?view=1&thumb=0&index=3&middle=3&ring=3&pinky=3&parts=palm,thumb") == 200 ]] && ok || bad "parts without the damaged one"
"$hp" synth --random 3 --size 160 -o "$dir/q.png" >/dev/null 2>&1
[[ $(curl -s -o "$dir/body" -w '%{http_code}' -H 'Content-Type: image/png' --data-binary "@$dir/q.png" "$url/estimate") == 200 ]] && ok || bad "estimate: $(cat "$dir/body")"
rss() { awk '/VmRSS/ {print $2}' "/proc/$pid/status"; }
for _ in $(seq 20); do code "/render?view=1&thumb=0&index=3&middle=3&ring=3&pinky=3" >/dev/null; done
before=$(rss)
for i in $(seq 50); do
  code "/render?view=1&thumb=0&index=3&middle=3&ring=3&pinky=3" >/dev/null
  code "/render?view=$i&thumb=x" >/dev/null
  curl -s -o /dev/null -H 'Content-Type: image/png' --data-binary 'garbage' "$url/estimate"
done
after=$(rss)
[[ $after -le $((before + before / 10)) ]] && ok || bad "memory grew from $before kB to $after kB"
[[ $(code /healthz) == 200 ]] && ok || bad "healthz after the fault rows"
kill -TERM $pid
wait $pid
[[ $? == 0 ]] && ok || bad "exit status after SIGTERM"
pid=
echo "db_faults: $pass passed, $fail failed (rss $before -> $after kB)"
[[ $fail == 0 ]]
