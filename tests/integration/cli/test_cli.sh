#!/usr/bin/env bash
# test_cli.sh HANDPOSE - the command line end to end: build a small database (4 views), render a
# pose as JSON and SVG, and the errors: an impossible combination (exit 2, the colliding fingers
# named), out-of-range, duplicated and missing pose fields (exit 2), a missing database (exit 1,
# pointing at `handpose build`), stats, the pose's OBJ, a scene file and an invalid one.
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
check build 0 "4 views" "$hp" build --out "$dir/h.db" --views 4 --index-stride 200
check stats 0 "component entries" "$hp" stats --db "$dir/h.db"
check render-json 0 '"surface": "palm"' "$hp" render --db "$dir/h.db" --pose view=1,roll=15,thumb=0,index=0,middle=0,ring=0,pinky=0
check render-parts 0 '"surface": "index"' "$hp" render --db "$dir/h.db" --pose view=2,thumb=0,index=0,middle=0,ring=0,pinky=0 --parts palm,index
# fingers without the palm: linked to it only, they are joined by it drawn as a hidden surface
# (hp_pose_render); the third set was left unconnected by the boundary-only ghost used before
check render-fingers 0 '"surface": "thumb"' "$hp" render --db "$dir/h.db" --pose view=0,thumb=0,index=0,middle=0,ring=0,pinky=0 --parts thumb,index,middle,ring,pinky
check render-fingers-bent 0 '"surface": "index"' "$hp" render --db "$dir/h.db" --pose view=3,thumb=3,index=4,middle=4,ring=4,pinky=4 --parts thumb,index,middle,ring,pinky
check render-fingers-through-palm 0 '"surface": "middle"' "$hp" render --db "$dir/h.db" --pose view=2,thumb=6,index=3,middle=2,ring=4,pinky=3 --parts ring,middle,index
check render-svg 0 '<svg' "$hp" render --db "$dir/h.db" --pose view=0,thumb=0,index=0,middle=0,ring=0,pinky=0 --format svg
check impossible 2 'index-middle' "$hp" render --db "$dir/h.db" --pose view=0,thumb=0,index=2,middle=0,ring=0,pinky=0
check view-range 2 'view must be an integer in \[0, 3\]' "$hp" render --db "$dir/h.db" --pose view=4,thumb=0,index=0,middle=0,ring=0,pinky=0
check duplicate 2 'index must be' "$hp" render --db "$dir/h.db" --pose view=0,thumb=0,index=0,index=1,middle=0,ring=0,pinky=0
check missing-field 2 'pinky is required' "$hp" render --db "$dir/h.db" --pose view=0,thumb=0,index=0,middle=0,ring=0
check bad-part 2 'not a part' "$hp" render --db "$dir/h.db" --pose view=0,thumb=0,index=0,middle=0,ring=0,pinky=0 --parts palm,elbow
check no-db 1 'handpose build' "$hp" render --db "$dir/none.db" --pose view=0,thumb=0,index=0,middle=0,ring=0,pinky=0
printf '%s' '{"components":[{"name":"A","boundaries":[{"points":[[0,0,0],[10,0,0],[10,10,0]],"closed":true,"left":"A"}]}]}' >"$dir/ok.json"
check scene 0 '"rings"' "$hp" render --scene "$dir/ok.json"
printf '%s' '{"components":[{"name":"A","boundaries":[{"points":[[0,0,0],[10,0,0],[10,10,0]],"closed":false,"left":"A"}]}]}' >"$dir/bad.json"
check scene-invalid 2 'does not close' "$hp" render --scene "$dir/bad.json"
check scene-svg-file 0 '' "$hp" render --scene "$dir/ok.json" --format svg -o "$dir/ok.svg"
grep -q '<path fill=.*d="M0 0 L10 0 L10 -10 Z"' "$dir/ok.svg" && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL scene-svg-file: $(head -c 300 "$dir/ok.svg")" >&2; }
check scene-format 2 'must be json or svg' "$hp" render --scene "$dir/ok.json" --format xml
check scene-unwritable 1 'cannot write' "$hp" render --scene "$dir/ok.json" -o "$dir/none/x.svg"
# every command's --help: its usage on stdout, exit 0
for c in build stats render mesh synth estimate serve bench healthcheck; do
  out=$("$hp" $c --help 2>/dev/null)
  rc=$?
  [[ $rc == 0 && $out == *"usage: handpose $c"* ]] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL $c --help: exit $rc, '${out:0:100}'" >&2; }
done
check help 0 'commands:' "$hp" --help
# serve refuses bad options before it opens the database (exit 2, the option named)
check serve-threads 2 'threads wants an integer in 1..256' "$hp" serve --db "$dir/h.db" --threads 0
check serve-budget 2 'budget wants an integer in 1..200000' "$hp" serve --db "$dir/h.db" --budget 200001
check serve-max-budget 2 'max-budget wants an integer in 1..200000' "$hp" serve --db "$dir/h.db" --max-budget 0
check serve-budget-above-max 2 '--budget 600 is above --max-budget 500' "$hp" serve --db "$dir/h.db" --budget 600 --max-budget 500
check serve-cache 2 'cache wants an integer' "$hp" serve --db "$dir/h.db" --cache -1
check serve-listen 2 "listen address 'nowhere': expected HOST:PORT" "$hp" serve --db "$dir/h.db" --listen nowhere
check serve-listen-port 2 'expected HOST:PORT' "$hp" serve --db "$dir/h.db" --listen 127.0.0.1:65536
check serve-unknown 2 "unexpected argument '--frob'" "$hp" serve --db "$dir/h.db" --frob 1
check mesh 0 '^g pinky' "$hp" mesh --db "$dir/h.db" --pose view=1,roll=15,thumb=0,index=0,middle=0,ring=0,pinky=0
check mesh-impossible 2 'index-middle' "$hp" mesh --db "$dir/h.db" --pose view=0,thumb=0,index=2,middle=0,ring=0,pinky=0
check usage 2 'unknown command' "$hp" frobnicate
# endless or huge input ends with a message, not in the OOM killer
check scene-endless 1 'larger than the 256 MiB a scene may have' "$hp" render --scene /dev/zero
truncate -s 65M "$dir/big.png"
check image-too-large 2 'larger than the 64 MiB an image may have' "$hp" estimate --db "$dir/h.db" "$dir/big.png"
echo "test_cli: $pass passed, $fail failed"
[[ $fail == 0 ]]
