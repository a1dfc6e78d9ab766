#!/usr/bin/env bash
# test_build.sh HANDPOSE - `handpose build` is deterministic for any --jobs (1, 2, 3 give the same
# bytes), and a build killed midway (kill -9) leaves the previous database intact, or none at all;
# the next build removes the killed build's temporary files and lock file; one stopped by SIGTERM,
# SIGINT or SIGHUP removes its own at once. A link as the output is followed and the replaced
# file's mode kept. While a builder holds
# a path's lock, a second build of it fails at once and touches nothing of the first one's.
set -u
hp=$1
dir=$(mktemp -d)
bg=
trap '[[ -n $bg ]] && kill -9 $bg 2>/dev/null; rm -rf "$dir"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*" >&2; }

for j in 1 2 3; do
    "$hp" build --out "$dir/j$j.db" --views 4 --jobs "$j" --no-index 2>"$dir/j$j.log" || bad "build --jobs $j: $(cat "$dir/j$j.log")"
done
[[ -s $dir/j1.db ]] && cmp -s "$dir/j1.db" "$dir/j2.db" && cmp -s "$dir/j1.db" "$dir/j3.db" && ok || bad "--jobs 1, 2, 3 differ"
# per view: a palm entry and one per finger setting (thumb 7, index 9, middle 8, ring 9, pinky 9)
grep -q "$((4 * (1 + 7 + 9 + 8 + 9 + 9))) entries" "$dir/j2.log" && ok || bad "entries: $(cat "$dir/j2.log")"

# start_midway OUT [SIGNAL]: starts a long build of OUT (SIGNAL at its default action, which a
# background job's SIGINT is not) and returns once its temporary file exists; bg is its pid.
start_midway() {
    env ${2:+--default-signal="$2"} "$hp" build --out "$1" --views 400 --jobs 2 --no-index 2>/dev/null &
    bg=$!
    for _ in $(seq 600); do
        compgen -G "$1.build-$bg.tmp" >/dev/null && break
        sleep 0.05
    done
    sleep 0.5
}
# kill_midway OUT: a long build of OUT killed -9 once its temporary file exists.
kill_midway() {
    start_midway "$1"
    kill -9 $bg
    wait $bg 2>/dev/null
    bg=
}
cp "$dir/j1.db" "$dir/h.db"
cp "$dir/j1.db" "$dir/ref.db"
kill_midway "$dir/h.db"
cmp -s "$dir/h.db" "$dir/ref.db" && ok || bad "the previous database changed after kill -9"
compgen -G "$dir/h.db.*.tmp" >/dev/null && ok || bad "no temporary file of the killed build (killed too late?)"
kill_midway "$dir/new.db"
[[ ! -e $dir/new.db ]] && ok || bad "a killed first build left a database"
compgen -G "$dir/new.db.build-*.tmp" >/dev/null && ok || bad "no temporary file of the killed first build (killed too late, or it never ran?)"
[[ -e $dir/h.db.lock && -e $dir/new.db.lock ]] && ok || bad "a killed build left no lock file (killed too late?)"
"$hp" build --out "$dir/h.db" --views 4 --jobs 2 --no-index 2>/dev/null || bad "rebuild after kill"
"$hp" build --out "$dir/new.db" --views 4 --jobs 2 --no-index 2>/dev/null || bad "first build after kill"
cmp -s "$dir/h.db" "$dir/ref.db" && cmp -s "$dir/new.db" "$dir/ref.db" && ok || bad "rebuilt databases differ"
left=$(cd "$dir" && ls *.tmp *.lock 2>/dev/null)
[[ -z $left ]] && ok || bad "stale temporary or lock files left: $left"

# A build stopped by SIGTERM, SIGINT or SIGHUP (not -9) removes its own temporary files and
# lock, ends by that signal, and leaves the previous database as it was.
stop_midway() { # stop_midway SIGNAL
    start_midway "$dir/h.db" "$1"
    compgen -G "$dir/h.db.build-$bg.tmp" >/dev/null && ok || bad "$1: no temporary file (stopped too late?)"
    kill "-$1" $bg
    wait $bg 2>/dev/null
    local code=$?
    bg=
    [[ $code == $((128 + $(kill -l "$1"))) ]] && ok || bad "$1: exit $code, not by the signal"
    left=$(cd "$dir" && ls h.db.* 2>/dev/null)
    [[ -z $left ]] && ok || bad "$1: a stopped build left $left"
    cmp -s "$dir/h.db" "$dir/ref.db" && ok || bad "$1: the previous database changed"
}
for sig in TERM INT HUP; do stop_midway $sig; done

# A link is followed (the file it names is replaced, the link stays) and the replaced file's
# permission bits are kept; a link to nothing is refused.
cp "$dir/ref.db" "$dir/target.db"
chmod 0640 "$dir/target.db"
ln -s target.db "$dir/link.db"
"$hp" build --out "$dir/link.db" --views 5 --no-index 2>/dev/null || bad "build through a link"
[[ -L $dir/link.db && $(readlink "$dir/link.db") == target.db ]] && ok || bad "the link was replaced"
! cmp -s "$dir/target.db" "$dir/ref.db" && [[ $(stat -c %a "$dir/target.db") == 640 ]] && ok ||
    bad "the linked file: mode $(stat -c %a "$dir/target.db"), or not rebuilt"
ln -s nothing.db "$dir/dangling.db"
"$hp" build --out "$dir/dangling.db" --views 4 --no-index 2>"$dir/dangling.log" && bad "a link to nothing was built"
grep -q 'a link to nothing' "$dir/dangling.log" && [[ ! -e $dir/nothing.db ]] && ok || bad "dangling link: $(cat "$dir/dangling.log")"
rm -f "$dir/link.db" "$dir/target.db" "$dir/dangling.db"

# A live builder (flock(1) holding the lock for it) with a temporary file under a live pid.
touch "$dir/h.db.build-$$.tmp"
# The holder takes the lock on fd 9 and becomes `sleep` with it, so killing $bg frees it.
bash -c 'exec 9>"$1" && flock 9 && exec sleep 60' _ "$dir/h.db.lock" </dev/null >/dev/null 2>&1 &
bg=$!
for _ in $(seq 200); do
    flock -n "$dir/h.db.lock" true || break
    sleep 0.05
done
if "$hp" build --out "$dir/h.db" --views 4 --jobs 2 --no-index 2>"$dir/busy.log"; then
    bad "a second build of a locked path succeeded"
else
    grep -q "another build of .*h.db is running" "$dir/busy.log" && ok || bad "busy message: $(cat "$dir/busy.log")"
fi
[[ -e $dir/h.db.build-$$.tmp && -e $dir/h.db.lock ]] && ok || bad "the refused build removed the live builder's files"
cmp -s "$dir/h.db" "$dir/ref.db" && ok || bad "the refused build changed the database"
"$hp" build --out "$dir/other.db" --views 4 --jobs 2 --no-index 2>/dev/null && ok || bad "another path in the same folder was blocked"
kill $bg
wait $bg 2>/dev/null
bg=
"$hp" build --out "$dir/h.db" --views 4 --jobs 2 --no-index 2>/dev/null || bad "build after the holder let go"
left=$(cd "$dir" && ls *.tmp *.lock 2>/dev/null)
[[ -z $left ]] && ok || bad "files left after the holder let go: $left"
"$hp" stats --db "$dir/h.db" >/dev/null && ok || bad "stats on the rebuilt database"
echo "test_build: $pass passed, $fail failed"
[[ $fail == 0 ]]
