#!/usr/bin/env bash
# test_cli_args.sh HANDPOSE - the subcommands' options and output files: an option given twice or
# without its value, numbers with blanks or signs, and lists with repeats are refused (exit 2,
# the option named); -o replaces a regular file atomically with its mode kept, follows a symbolic
# link, writes a pipe in place, takes a name of 255 bytes, and never overwrites the database; a
# failed write to stdout exits non-zero.
set -u
hp=$(cd "$(dirname "$1")" && pwd)/$(basename "$1") # absolute: one check runs in another directory
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*" >&2; }
check() { # check NAME EXPECTED-EXIT GREP-PATTERN(stderr+stdout) CMD...
  local name=$1 want=$2 pat=$3
  shift 3
  out=$("$@" 2>&1)
  rc=$?
  if [[ $rc == "$want" ]] && grep -q -- "$pat" <<<"$out"; then ok; else
    bad "$name: exit $rc (want $want), output: ${out:0:300}"
  fi
}
P=view=0,thumb=0,index=0,middle=0,ring=0,pinky=0
"$hp" build --out "$dir/h.db" --views 4 --no-index >/dev/null 2>&1 || { echo "build failed" >&2; exit 1; }
db=$dir/h.db

# options
check twice 2 "option '--pose' given twice" "$hp" render --db "$db" --pose "$P" --pose "$P"
check twice-o 2 "option '-o' given twice" "$hp" mesh --db "$db" --pose "$P" -o "$dir/a" -o "$dir/b"
check twice-alias 2 "option '-o' given twice" "$hp" build --out "$dir/x.db" -o "$dir/y.db"
check twice-flag 2 "option '--no-index' given twice" "$hp" build --no-index --no-index
check twice-serve 2 "option '--db' given twice" "$hp" serve --db "$db" --db "$db"
check no-value 2 "option '--pose' wants a value" "$hp" render --db "$db" --pose
check no-value-bench 2 "option '--queries' wants a value" "$hp" bench estimate --queries
check unknown 2 "unexpected argument '--frob'" "$hp" stats --frob
check scene-db 2 "--db goes with --pose" "$hp" render --scene "$dir/none.json" --db "$db"
check blank 2 'threads wants an integer' "$hp" serve --db "$db" --threads ' 7'
check minus-zero 2 'budget wants an integer' "$hp" estimate --db "$db" --budget ' -0' x.png
check plus-zero 2 'vp-cache wants an integer' "$hp" estimate --db "$db" --vp-cache +0 x.png
check plus 2 'jobs wants an integer' "$hp" build --jobs +4
check blank-build 2 'views wants an integer' "$hp" build --views ' 4'
check hex-timeout 2 'timeout must be' "$hp" healthcheck --timeout 0x2
check exp-timeout 2 'timeout must be' "$hp" healthcheck --timeout 1e1
check signed-port 2 'port must be' "$hp" healthcheck --url http://127.0.0.1:+18555/
check strategies-repeat 2 'strategies wants' "$hp" bench estimate --strategies vptree,vptree
check strategies-empty 2 'strategies wants' "$hp" bench estimate --strategies vptree,
check strategies-long 2 'strategies wants' "$hp" bench estimate --strategies "vptree$(printf ',%.0s' $(seq 60))bogus"
check budgets-repeat 2 'budgets wants' "$hp" bench estimate --budgets 100,100
check budgets-trailing 2 'budgets wants' "$hp" bench estimate --budgets 100,
check report-modes 2 'not both' "$hp" bench report --quick --tiny
: >"$dir/file"
check report-out-file 1 'Not a directory' "$hp" bench report --tiny --out "$dir/file" --db "$db"
out=$("$hp" mesh --db "$db" --pose "view=0,roll=-0,thumb=0,index=0,middle=0,ring=0,pinky=0" | head -1)
[[ $out == *"roll 0,"* ]] && ok || bad "roll=-0: '$out'"

# output files
cp "$db" "$dir/c.db"
ln -s c.db "$dir/link.db"
check over-db 2 'would overwrite the database' "$hp" mesh --db "$dir/c.db" --pose "$P" -o "$dir/c.db"
check over-db-link 2 'would overwrite the input' "$hp" render --db "$dir/link.db" --pose "$P" -o "$dir/c.db"
"$hp" stats --db "$dir/c.db" >/dev/null 2>&1 && ok || bad "the database was damaged"
echo old >"$dir/t.json"
chmod 600 "$dir/t.json"
ln -s t.json "$dir/l.json"
check through-link 0 '' "$hp" render --db "$db" --pose "$P" -o "$dir/l.json"
[[ -L $dir/l.json && $(stat -c %a "$dir/t.json") == 600 ]] && grep -q '"surface": "palm"' "$dir/t.json" && ok ||
  bad "link or mode not kept: $(ls -l "$dir/l.json" "$dir/t.json")"
# a link planted where an old build put its temporary file is left alone
echo victim >"$dir/victim"
(cd "$dir" && exec bash -c 'ln -s victim "p.json.tmp.$$"; exec "$0" render --db h.db --pose "$1" -o p.json' "$hp" "$P") >/dev/null 2>&1
[[ $(cat "$dir/victim") == victim && -f $dir/p.json && ! -L $dir/p.json ]] && ok || bad "planted link written through"
mkfifo "$dir/fifo"
(cat "$dir/fifo" >"$dir/from-fifo") &
check fifo 0 '' "$hp" render --db "$db" --pose "$P" -o "$dir/fifo"
wait
[[ -p $dir/fifo ]] && grep -q '"surface": "palm"' "$dir/from-fifo" && ok || bad "the pipe was replaced or not written"
# a descriptor named as a file is written, not replaced: a pipe, and a file opened for appending
out=$("$hp" render --db "$db" --pose "$P" -o /dev/stdout | head -c 100)
[[ $out == *'"polygons"'* || $out == *'"surface"'* ]] && ok || bad "-o /dev/stdout into a pipe: '${out:0:80}'"
echo first >"$dir/log"
"$hp" render --db "$db" --pose "$P" -o /dev/stdout >>"$dir/log" 2>/dev/null
("$hp" render --db "$db" --pose "$P" -o /dev/fd/3) 3>>"$dir/log" 2>/dev/null
# however the directory is spelled, and the process's own /proc/PID/fd
"$hp" render --db "$db" --pose "$P" -o /dev/./stdout >>"$dir/log" 2>/dev/null
"$hp" render --db "$db" --pose "$P" -o //dev/stdout >>"$dir/log" 2>/dev/null
bash -c 'exec "$0" render --db "$1" --pose "$2" -o "/proc/$$/fd/3"' "$hp" "$db" "$P" 3>>"$dir/log" 2>/dev/null
(cd /dev/fd && exec "$hp" render --db "$db" --pose "$P" -o 3) 3>>"$dir/log" 2>/dev/null # a bare name
[[ $(head -1 "$dir/log") == first && $(grep -c '"surface": "palm"' "$dir/log") -ge 6 ]] && ok || bad "appended log replaced: $(head -c 100 "$dir/log")"
# set-user-ID is not carried over to the new file
echo x >"$dir/suid.json"
chmod 4755 "$dir/suid.json"
check suid 0 '' "$hp" render --db "$db" --pose "$P" -o "$dir/suid.json"
[[ $(stat -c %a "$dir/suid.json") == 755 ]] && ok || bad "mode after replacing a 4755 file: $(stat -c %a "$dir/suid.json")"
long=$(printf 'n%.0s' $(seq 255))
check long-name 0 '' "$hp" render --db "$db" --pose "$P" -o "$dir/$long"
[[ -s $dir/$long ]] && ok || bad "255-byte name not written"
mkdir "$dir/d"
check out-dir 1 'Is a directory' "$hp" render --db "$db" --pose "$P" -o "$dir/d"
check scene-dir 1 'Is a directory' "$hp" render --scene "$dir/d"
check db-dir 1 'Is a directory' "$hp" render --db "$dir/d" --pose "$P"
# a FIFO as the database is refused at once (reading its header waited for a writer for ever)
mkfifo "$dir/fifo.db"
check db-fifo 1 'not a regular file' timeout 10 "$hp" stats --db "$dir/fifo.db"
check db-fifo-render 1 'not a regular file' timeout 10 "$hp" render --db "$dir/fifo.db" --pose "$P"
check build-dir 1 "^handpose build: $dir/d exists and is not a file" "$hp" build --out "$dir/d" --views 4
leftover=$(find "$dir" -name '.handpose-*' | wc -l)
[[ $leftover == 0 ]] && ok || bad "$leftover temporary files left"

# stdout
if [[ -w /dev/full ]]; then
  for args in "stats --db $db" "help" "render --help" "render --db $db --pose $P" "mesh --db $db --pose $P"; do
    # shellcheck disable=SC2086
    "$hp" $args >/dev/full 2>"$dir/err"
    rc=$?
    [[ $rc != 0 ]] && grep -q 'cannot write to stdout' "$dir/err" && ok || bad "'$args' to /dev/full: exit $rc, $(head -c 200 "$dir/err")"
  done
fi
echo "test_cli_args: $pass passed, $fail failed"
[[ $fail == 0 ]]
