#!/usr/bin/env bash
# test_cli.sh HANDPOSE - `handpose synth` end to end: PNG and JPEG files with the truth JSON on
# stdout, the same bytes for the same seed, --pose with --roll, and every bad argument refused
# with exit 2 and a message (no file left behind).
set -u
hp=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
pass=0 fail=0
check() { # check NAME EXPECTED-EXIT GREP-PATTERN(stderr+stdout) CMD...
  local name=$1 want=$2 pat=$3
  shift 3
  out=$("$@" 2>&1)
  rc=$?
  if [[ $rc == "$want" ]] && grep -q -- "$pat" <<<"$out"; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "FAIL $name: exit $rc (want $want), output: ${out:0:300}" >&2
  fi
}
ok() { # ok NAME CONDITION...
  if "${@:2}"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL $1" >&2; fi
}
pose=view=3,roll=30,thumb=1,index=1,middle=0,ring=4,pinky=4
check random 0 '"seed":7,"source":"random"' "$hp" synth --random 7 --size 96 -o "$dir/a.png"
ok png-signature cmp -s -n 8 "$dir/a.png" <(printf '\x89PNG\r\n\x1a\n')
check random-again 0 '"nearest":{"view":' "$hp" synth --random 7 --size 96 -o "$dir/b.png"
ok same-bytes cmp -s "$dir/a.png" "$dir/b.png"
check jpeg 0 '"projection":"perspective"' "$hp" synth --random 8 --size 64 --noise 3 --blur 0.8 --jpeg 70 -o "$dir/c.jpg"
ok jpeg-signature cmp -s -n 3 "$dir/c.jpg" <(printf '\xff\xd8\xff')
check png-with-jpeg-artefacts 0 '"width":64' "$hp" synth --random 8 --size 64 --jpeg 50 -o "$dir/d.PNG"
check pose 0 '"source":"pose","view":3' "$hp" synth --pose "$pose" --orthographic --no-clutter --size 64 -o "$dir/e.png"
check pose-roll 0 '"roll":-45,' "$hp" synth --pose "${pose/roll=30,/}" --roll -45 --seed 3 --size 64 -o "$dir/f.png"
check roll-minus-zero 0 '"roll":0,' "$hp" synth --random 1 --roll -0 --size 64 -o "$dir/z.png"
# the image replaces -o only once its truth is out: stdout full, the old file stays
if [[ -w /dev/full ]]; then
  echo old >"$dir/keep.png"
  "$hp" synth --random 1 --size 64 -o "$dir/keep.png" >/dev/full 2>"$dir/err"
  rc=$?
  [[ $rc == 1 && $(cat "$dir/keep.png") == old ]] && grep -q 'image was not written' "$dir/err" && ok stdout-full true ||
    { fail=$((fail + 1)); echo "FAIL stdout-full: exit $rc, $(head -c 100 "$dir/keep.png" | tr -d '\0')" >&2; }
fi
# stdout a pipe whose reader is gone: no signal death with the temporary file left beside -o
echo old >"$dir/pipe.png"
{ sleep 0.3; "$hp" synth --random 1 --size 64 -o "$dir/pipe.png" 2>"$dir/err"; echo $? >"$dir/rc"; } | true
left=$(find "$dir" -name '.handpose-*' | wc -l)
[[ $(cat "$dir/rc") == 1 && $left == 0 && $(cat "$dir/pipe.png") == old ]] && ok broken-pipe true ||
  { fail=$((fail + 1)); echo "FAIL broken-pipe: exit $(cat "$dir/rc"), $left temporary files" >&2; }
check pose-roll-twice 2 'give the roll once' "$hp" synth --pose "$pose" --roll -45 --size 64 -o "$dir/f2.png"
check pose-fields 0 '"joints":{"thumb":{"cmc_flex":0,"cmc_abd":35' "$hp" synth --pose "$pose" --size 64 -o "$dir/g.png"
check random-roll 0 '"roll":12.5,' "$hp" synth --random 9 --roll 12.5 --size 64 -o "$dir/h.png"

check no-source 2 'exactly one of --pose' "$hp" synth -o "$dir/x.png"
check both-sources 2 'exactly one of --pose' "$hp" synth --random 1 --pose "$pose" -o "$dir/x.png"
check no-output 2 '-o IMG.png' "$hp" synth --random 1
check bad-ext 2 'must end in .png' "$hp" synth --random 1 -o "$dir/x.gif"
check stdout-output 2 'must end in .png' "$hp" synth --random 1 -o -
check bad-seed 2 '--random must be a seed' "$hp" synth --random -1 -o "$dir/x.png"
check seed-words 2 '--random must be a seed' "$hp" synth --random 12abc -o "$dir/x.png"
check seed-overflow 2 '--random must be a seed' "$hp" synth --random 18446744073709551616 -o "$dir/x.png"
check seed-with-random 2 '--seed goes with --pose' "$hp" synth --random 1 --seed 2 -o "$dir/x.png"
check size-small 2 '--size must be' "$hp" synth --random 1 --size 16 -o "$dir/x.png"
check size-big 2 '--size must be' "$hp" synth --random 1 --size 5000 -o "$dir/x.png"
check size-float 2 '--size must be' "$hp" synth --random 1 --size 3.5e2 -o "$dir/x.png"
check noise-neg 2 '--noise must be' "$hp" synth --random 1 --noise -2 -o "$dir/x.png"
check noise-nan 2 '--noise must be' "$hp" synth --random 1 --noise nan -o "$dir/x.png"
check blur-big 2 '--blur must be' "$hp" synth --random 1 --blur 101 -o "$dir/x.png"
check jpeg-zero 2 '--jpeg must be' "$hp" synth --random 1 --jpeg 0 -o "$dir/x.jpg"
check jpeg-big 2 '--jpeg must be' "$hp" synth --random 1 --jpeg 101 -o "$dir/x.jpg"
check roll-range 2 '--roll must be' "$hp" synth --random 1 --roll 400 -o "$dir/x.png"
check roll-inf 2 '--roll must be' "$hp" synth --random 1 --roll inf -o "$dir/x.png"
check roll-hex 2 '--roll must be' "$hp" synth --random 1 --roll 0x10 -o "$dir/x.png"
check roll-blank 2 '--roll must be' "$hp" synth --random 1 --roll " 5" -o "$dir/x.png"
check roll-tiny 0 '"roll":' "$hp" synth --pose view=3,thumb=1,index=1,middle=0,ring=4,pinky=4 --roll 1e-320 --size 64 -o "$dir/tiny.png"
check distance 2 '--distance must be' "$hp" synth --random 1 --distance 10 -o "$dir/x.png"
check repeated 2 "option '--size' given twice" "$hp" synth --random 1 --size 64 --size 64 -o "$dir/x.png"
check unknown 2 "unexpected argument '--frobnicate'" "$hp" synth --random 1 --frobnicate
check missing-value 2 "option '--size' wants a value" "$hp" synth --random 1 -o "$dir/x.png" --size
check pose-view 2 'view must be an integer in \[0, 129\]' "$hp" synth --pose view=130,thumb=0,index=0,middle=0,ring=0,pinky=0 -o "$dir/x.png"
check pose-missing 2 'pinky is required' "$hp" synth --pose view=0,thumb=0,index=0,middle=0,ring=0 -o "$dir/x.png"
check pose-impossible 2 'these fingers collide: index-middle' "$hp" synth --pose view=0,thumb=0,index=2,middle=0,ring=0,pinky=0 -o "$dir/x.png"
check no-dir 1 'cannot write' "$hp" synth --random 1 --size 64 -o "$dir/none/x.png"
ok nothing-left test ! -e "$dir/x.png" -a ! -e "$dir/x.jpg"
ok no-temp-files test -z "$(ls "$dir" | grep tmp)"
echo "synth_cli: $pass passed, $fail failed"
[[ $fail == 0 ]]
