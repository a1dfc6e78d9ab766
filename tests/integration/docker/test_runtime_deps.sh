#!/usr/bin/env bash
# test_runtime_deps.sh HANDPOSE SRC BUILD - the container without a Docker engine:
#  1. docker/Dockerfile's shape: stages `build` and `runtime` on debian:bookworm, each installing its
#     own docker/packages list through docker/install-deps.sh (the same file, not a copy), apt lists
#     removed, non-root USER, EXPOSE 8080, one HEALTHCHECK on /healthz, serve on 0.0.0.0:8080 over
#     the database built at image build, every COPY source present; compose.yaml's demo settings.
#  2. the Dockerfile's CMD and HEALTHCHECK and compose.yaml's command, run by this binary on
#     127.0.0.1:0 over a small database: the arguments are ones `handpose serve` accepts.
#  3. every shared library that ldd resolves for the binary and for the OpenCV libraries the vision
#     shim links is shipped by a package of runtime.txt's dependency closure or of the base image
#     (Priority required/Essential and their closure); removing a listed package that ships one is
#     detected (the check has teeth); no build tools and only OpenCV core/imgproc/imgcodecs.
set -u
hp=$1 src=$2 bld=$3
df=$src/docker/Dockerfile cf=$src/docker/compose.yaml
dir=$(mktemp -d)
pid=
trap '[[ -n $pid ]] && kill $pid 2>/dev/null; rm -rf "$dir"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*" >&2; }
check() { # check "what" command...: passes when the command succeeds
    local what=$1
    shift
    if "$@"; then ok; else bad "$what"; fi
}

# --- 1. Dockerfile: one instruction a line as "STAGE<TAB>INSTRUCTION<TAB>ARGS" (continuations
# joined, comments and the parser directive dropped).
awk -v OFS='\t' '
    function flush() { if (cur != "") { n = split(cur, w, " "); ins = toupper(w[1]);
        args = substr(cur, length(w[1]) + 2); if (ins == "FROM") stage++;
        print stage, ins, args; cur = "" } }
    /^[ \t]*#/ && cur == "" { next }
    /^[ \t]*$/ { next }
    { line = $0; sub(/^[ \t]+/, "", line); cont = sub(/\\[ \t]*$/, "", line);
      cur = cur (cur == "" ? "" : " ") line; if (!cont) flush() }
    END { flush() }' "$df" >"$dir/ins"
stage_of() { awk -F'\t' -v s="$1" '$1 == s' "$dir/ins"; }
ins() { awk -F'\t' -v s="$1" -v i="$2" '$1 == s && $2 == i { print $3 }' "$dir/ins"; }
froms=$(awk -F'\t' '$2 == "FROM" { print $3 }' "$dir/ins")
check "two stages: build and runtime on debian:bookworm (got: $froms)" \
    test "$froms" == $'debian:bookworm AS build\ndebian:bookworm AS runtime'
check "no ADD (sources come by COPY, nothing is downloaded)" \
    test -z "$(awk -F'\t' '$2 == "ADD"' "$dir/ins")"
check "no apt-get install outside docker/install-deps.sh" \
    test -z "$(grep -i 'apt-get install\|apt install' <(cut -f3 "$dir/ins"))"

# Each stage's list: the script and the list it reads must be COPYed from the repository's own
# files to DIR/install-deps.sh and DIR/packages/LIST.txt, and a RUN must call it with LIST.
stage_list() { # stage_list STAGE LIST: prints nothing on success, the problem otherwise
    local s=$1 list=$2 script lst
    script=$(ins "$s" COPY | awk '$1 == "docker/install-deps.sh" { print $2 }')
    lst=$(ins "$s" COPY | awk -v f="docker/packages/$list.txt" '$1 == f { print $2 }')
    [[ -n $script && -n $lst ]] || { echo "stage $s copies no install-deps.sh or $list.txt"; return; }
    [[ $(dirname "$script")/packages/$list.txt == "$lst" ]] ||
        { echo "stage $s: $lst is not where $script reads its lists"; return; }
    ins "$s" RUN | grep -qE "(^| )bash $script $list( |$)" || echo "stage $s does not run $script $list"
}
check "build stage installs build.txt: $(stage_list 1 build)" test -z "$(stage_list 1 build)"
check "runtime stage installs runtime.txt: $(stage_list 2 runtime)" test -z "$(stage_list 2 runtime)"
check "runtime stage installs nothing of build.txt or test.txt" \
    test -z "$(stage_of 2 | grep -E 'build\.txt|test\.txt|install-deps\.sh (build|test)')"
check "runtime stage removes the apt lists in its install RUN" \
    grep -q 'install-deps.sh runtime.*rm -rf /var/lib/apt/lists' <(ins 2 RUN)
check "build stage builds handpose Release" \
    grep -q 'CMAKE_BUILD_TYPE=Release.*--target handpose' <(ins 1 RUN)
check "runtime stage takes the binary from the build stage" \
    grep -q '^--from=build ' <(ins 2 COPY)
user=$(ins 2 USER | tail -1)
check "runtime USER is set and not root (got '$user')" \
    test -n "$user" -a "$user" != root -a "$user" != 0 -a "${user%%:*}" != root -a "${user%%:*}" != 0
check "the runtime user is created in the image" grep -q "useradd .*$user\$" <(ins 2 RUN)
check "EXPOSE 8080" test "$(ins 2 EXPOSE)" == 8080
check "exactly one HEALTHCHECK, in the runtime stage" \
    test "$(awk -F'\t' '$2 == "HEALTHCHECK"' "$dir/ins" | cut -f1)" == 2
# JSON arrays of the exec forms, one word a line.
words() { grep -o '\[.*\]' | grep -o '"[^"]*"' | tr -d '"'; }
ins 2 HEALTHCHECK | sed 's/.*CMD //' | words >"$dir/health"
{ ins 2 ENTRYPOINT | words; ins 2 CMD | words; } >"$dir/cmd"
check "HEALTHCHECK runs handpose healthcheck on 127.0.0.1:8080/healthz" \
    test "$(sed -n '2p;4p' "$dir/health" | tr '\n' ' ')" == "healthcheck http://127.0.0.1:8080/healthz "
check "HEALTHCHECK has interval, timeout and retries" \
    grep -q -- '--interval=.*--timeout=.*--retries=' <(ins 2 HEALTHCHECK)
check "ENTRYPOINT is the installed binary, CMD serves" \
    test "$(head -2 "$dir/cmd" | tr '\n' ' ')" == "/usr/local/bin/handpose serve "
arg() { grep -A1 -x -- "$2" "$1" | sed -n 2p; } # arg FILE --flag: the flag's value
check "serve listens on 0.0.0.0:8080" test "$(arg "$dir/cmd" --listen)" == 0.0.0.0:8080
dbpath=$(arg "$dir/cmd" --db)
check "the database serve reads ($dbpath) is built at image build before USER" \
    grep -q "handpose build --out $dbpath" <(stage_of 2 | sed "/\tUSER\t/q" | cut -f3)
webpath=$(arg "$dir/cmd" --web)
check "serve's --web ($webpath) is where the runtime stage puts web/" \
    grep -qx "web/\? $webpath/\?" <(ins 2 COPY)
probe=$(arg "$dir/health" --timeout) limit=$(ins 2 HEALTHCHECK | sed -n 's/.*--timeout=\([0-9]*\)s.*/\1/p')
check "the probe's own timeout (${probe}s) ends before Docker's (${limit}s)" \
    test -n "$probe" -a -n "$limit" -a "${probe%.*}" -lt "${limit:-0}"
check "the HEALTHCHECK binary is the ENTRYPOINT" test "$(head -1 "$dir/health")" == "$(head -1 "$dir/cmd")"
while read -r from; do
    [[ -e $src/$from ]] && ok || bad "COPY source $from is not in the repository"
done < <({ ins 1 COPY; ins 2 COPY | grep -v '^--from='; } | awk '{ print $1 }' | sort -u)

# compose.yaml: one service built from this Dockerfile, the demo settings.
check "compose has exactly one service" \
    test "$(awk '/^services:/ { s = 1; next } /^[^ #]/ { s = 0 } s && /^  [a-z][a-z0-9_-]*:/' "$cf" | wc -l)" == 1
for want in 'context: \.\.$' 'dockerfile: docker/Dockerfile$' 'read_only: true$' \
    'restart: (always|unless-stopped|on-failure)' '- "[0-9.:]*8080:8080"' '^    tmpfs:' \
    '^ *# .*--threads' '^ *# .*--budget'; do
    check "compose.yaml has /$want/" grep -Eq -- "$want" "$cf"
done
grep -E '^    command: \[' "$cf" | words >"$dir/compose_cmd"
check "compose command serves on 0.0.0.0:8080 over the image's database" \
    test "$(head -1 "$dir/compose_cmd") $(arg "$dir/compose_cmd" --listen) $(arg "$dir/compose_cmd" --db)" \
    == "serve 0.0.0.0:8080 $dbpath"

# --- 2. The exec forms, run here: 127.0.0.1:0 for the listen address, a small database for the
# image's, the source web/ for the installed one.
"$hp" build --out "$dir/h.db" --views 4 --no-index >/dev/null 2>&1 || bad "build a small database"
run_serve() { # run_serve ARGFILE: starts serve with the file's arguments, substituted; sets port
    local a=() w
    while read -r w; do
        case $w in
        0.0.0.0:8080) w=127.0.0.1:0 ;;
        "$dbpath") w=$dir/h.db ;;
        /usr/share/handpose/web) w=$src/web ;;
        esac
        a+=("$w")
    done <"$1"
    : >"$dir/log"
    "$hp" "${a[@]}" 2>"$dir/log" &
    pid=$!
    port=
    for _ in $(seq 100); do
        port=$(sed -n 's/.*(port \([0-9]*\)).*/\1/p' "$dir/log" | head -1)
        [[ -n $port ]] && break
        kill -0 $pid 2>/dev/null || break
        sleep 0.05
    done
}
stop_serve() {
    kill -TERM $pid
    wait $pid
    local rc=$?
    pid=
    return $rc
}
# The commented settings of compose.yaml ("--flag", "value" pairs), added to its command.
{ cat "$dir/compose_cmd"; grep -oE '^ *#   "--[a-z-]+", "[^"]*"' "$cf" | grep -o '"[^"]*"' | tr -d '"'; } \
    >"$dir/compose_tuned"
check "compose.yaml comments --threads, --budget and --max-budget settings" \
    test "$(grep -cxE -- '--threads|--budget|--max-budget' "$dir/compose_tuned")" == 3
for form in cmd compose_cmd compose_tuned; do
    tail -n +2 "$dir/$form" >"$dir/args" # the binary comes from $hp, not the image's path
    [[ $form == compose_* ]] && cp "$dir/$form" "$dir/args"
    run_serve "$dir/args"
    if [[ -n $port ]]; then
        ok
        h=()
        while read -r w; do h+=("${w/127.0.0.1:8080/127.0.0.1:$port}"); done < <(tail -n +2 "$dir/health")
        check "$form: the HEALTHCHECK passes against it" "$hp" "${h[@]}"
        check "$form: serve exits 0 on SIGTERM" stop_serve
        check "$form: the HEALTHCHECK fails once it is gone" test "$("$hp" "${h[@]}" 2>&1; echo $?)" != 0
    else
        bad "$form: serve did not start with $(tr '\n' ' ' <"$dir/args"): $(cat "$dir/log")"
        kill $pid 2>/dev/null
        pid=
    fi
done

# --- 3. Libraries against packages.
grep -v '^[[:space:]]*\(#\|$\)' "$src/docker/packages/runtime.txt" | tr -d ' \t' >"$dir/runtime"
check "runtime.txt lists packages" test -s "$dir/runtime"
dpkg-query -W -f='${Package}\t${db:Status-Abbrev}\t${Priority}\t${Essential}\t${Provides}\t${Pre-Depends}, ${Depends}\n' \
    >"$dir/status"
# closure ROOTS... : the packages apt would install with --no-install-recommends, per installed
# metadata: of each alternative group the first installed one (a virtual name by an installed
# provider), and none for a group that BASE (a file of names, may be empty) already satisfies.
closure() {
    awk -F'\t' -v roots="$*" -v basefile="$base" '
        function norm(d) { gsub(/\([^)]*\)|[ \t]/, "", d); sub(/:.*/, "", d); return d }
        FILENAME == basefile { inbase[$1] = 1; next }
        $2 !~ /^ii/ { next }
        { inst[$1] = 1; deps[$1] = $6; n = split($5, pv, ",");
          for (i = 1; i <= n; i++) { v = norm(pv[i]); if (v != "") prov[v] = prov[v] " " $1 } }
        function real(a,    m, p) { if (a in inst) return a; if (a in prov) {
            m = split(prov[a], p, " "); return p[1] } return "" }
        function satisfied(a,    m, p, k) { if (a in inbase) return 1; if (a in prov) {
            m = split(prov[a], p, " "); for (k = 1; k <= m; k++) if (p[k] in inbase) return 1 }
            return 0 }
        END {
            nq = split(roots, q, " ");
            for (i = 1; i <= nq; i++) { if (!(q[i] in inst)) { print "NOT-INSTALLED " q[i]; continue }
                seen[q[i]] = 1 }
            for (h = 1; h <= nq; h++) {
                if (!(q[h] in seen)) continue
                ng = split(deps[q[h]], g, ",")
                for (i = 1; i <= ng; i++) {
                    na = split(g[i], alt, "|"); pick = ""; done = 0
                    for (j = 1; j <= na; j++) { a = norm(alt[j]); if (a != "" && satisfied(a)) done = 1 }
                    for (j = 1; j <= na && !done && pick == ""; j++) pick = real(norm(alt[j]))
                    if (pick != "" && !(pick in seen)) { seen[pick] = 1; q[++nq] = pick }
                }
            }
            for (p in seen) print p
        }' "$base" "$dir/status"
}
base=$dir/none
: >"$base"
required=$(awk -F'\t' '$2 ~ /^ii/ && ($3 == "required" || $4 == "yes") { print $1 }' "$dir/status" | sort -u)
closure $required | sort -u >"$dir/base"
check "the base image's set has libc6, apt and passwd (useradd)" \
    test "$(grep -cxE 'libc6|apt|passwd' "$dir/base")" == 3
base=$dir/base
closure $(cat "$dir/runtime") | sort -u >"$dir/provided"
check "every runtime.txt package is a known, installed Debian package: $(grep NOT-INSTALLED "$dir/provided" | tr '\n' ' ')" \
    test -z "$(grep NOT-INSTALLED "$dir/provided")"
# One apt-cache call for all (each call reads the whole cache): packages with a candidate.
apt-cache policy $(cat "$dir/runtime") 2>/dev/null |
    awk '/^[^ ]/ { p = $1; sub(/:$/, "", p) } /^  Candidate:/ && $2 != "(none)" { print p }' >"$dir/cand"
while read -r p; do
    grep -qx "$p" "$dir/cand" && ok || bad "runtime.txt: no installable candidate for $p"
done <"$dir/runtime"
check "no build tools or -dev packages in runtime.txt" \
    test -z "$(grep -E -- '-dev$|^(build-essential|gcc.*|g\+\+.*|cmake|make|pkg-config|curl|wget|clang.*)$' "$dir/runtime")"
check "OpenCV in the runtime closure is core, imgproc and imgcodecs only: $(grep '^libopencv' "$dir/provided" | tr '\n' ' ')" \
    test "$(grep '^libopencv' "$dir/provided" | tr '\n' ' ')" == "libopencv-core406 libopencv-imgcodecs406 libopencv-imgproc406 "

# The objects whose libraries must be there: the binary and the OpenCV libraries the vision shim
# links (from the build's cache), which the binary carries once it links the shim.
objs=("$hp")
for m in core imgproc imgcodecs; do
    lib=$(sed -n "s/^HP_OPENCV_${m}_LIBRARY:FILEPATH=//p" "$bld/CMakeCache.txt")
    [[ -n $lib ]] && objs+=("$(readlink -f "$lib")") || bad "no HP_OPENCV_${m}_LIBRARY in the build cache"
done
# Libraries as "SONAME<TAB>PATH" (the loader as its own entry), all objects together.
for o in "${objs[@]}"; do
    [[ $o != "$hp" ]] && printf '%s\t%s\n' "$(basename "$o")" "$o"
    ldd "$o" | awk '/=> not found/ { print $1 "\tNOT-FOUND"; next }
        /=> \// { print $1 "\t" $3; next } /^\t\// { n = split($1, p, "/"); print p[n] "\t" $1 }'
done | sort -u >"$dir/libs"
# The image builds without HP_SANITIZE: a sanitizer build's runtimes are not the image's to carry.
if grep -qx 'HP_SANITIZE:BOOL=ON' "$bld/CMakeCache.txt"; then
    grep -vE '^lib(asan|ubsan|lsan|tsan)\.so' "$dir/libs" >"$dir/l" && mv "$dir/l" "$dir/libs"
fi
check "ldd resolves every library: $(grep NOT-FOUND "$dir/libs" | cut -f1 | tr '\n' ' ')" \
    test -z "$(grep NOT-FOUND "$dir/libs")"
check "ldd lists the binary's libraries (libmicrohttpd, libsqlite3, libcjson, libc)" \
    test "$(grep -cE '^(libmicrohttpd|libsqlite3|libcjson|libc)\.so' "$dir/libs")" == 4
# Every installed file as "PATH<TAB>PACKAGE" (dpkg's own lists: one pass instead of a dpkg -S
# per library). A library's package: its path's owner, else its /usr-merged twin's, else its
# link target's.
awk '{ f = FILENAME; sub(/.*\//, "", f); sub(/\.list$/, "", f); sub(/:.*/, "", f); print $0 "\t" f }' \
    /var/lib/dpkg/info/*.list >"$dir/files"
while IFS=$'\t' read -r so path; do
    [[ $path == /usr/* ]] && twin=${path#/usr} || twin=/usr$path
    printf '%s\t%s\t%s\t%s\t%s\n' "$so" "$path" "$path" "$twin" "$(readlink -f "$path")"
done < <(grep -v NOT-FOUND "$dir/libs") |
    awk -F'\t' 'FILENAME == ARGV[1] { if (!($1 in own)) own[$1] = $2; next }
        { p = ($3 in own) ? own[$3] : ($4 in own) ? own[$4] : ($5 in own) ? own[$5] : "?";
          print $1 "\t" $2 "\t" p }' "$dir/files" - >"$dir/owners"
check "every library has a Debian package: $(awk -F'\t' '$3 == "?" { print $2 }' "$dir/owners" | tr '\n' ' ')" \
    test -z "$(awk -F'\t' '$3 == "?"' "$dir/owners")"
# missing SET: the libraries that neither SET's packages nor the base image's provide, by owner or
# by a file of that soname (a library reached through an alternatives link, say libblas.so.3).
missing() {
    awk -F'\t' 'FILENAME == ARGV[1] || FILENAME == ARGV[2] { have[$1] = 1; next }
        FILENAME == ARGV[3] { if ($2 in have) { n = split($1, q, "/"); file[q[n]] = 1 } next }
        !($3 in have) && !($1 in file) { print $1 " (" $2 ", package " $3 ")" }' \
        "$1" "$dir/base" "$dir/files" "$dir/owners"
}
check "every library is provided by runtime.txt's closure or the base image: $(missing "$dir/provided" | tr '\n' ';')" \
    test -z "$(missing "$dir/provided")"

# Teeth: with only the base image, the binary's own libraries are missing; and dropping each
# listed package that ships a library (and is not in the base) leaves a library missing unless
# the rest of the list still pulls that package in.
: >"$dir/set"
check "the base image alone lacks libmicrohttpd, libsqlite3 and libcjson" \
    test "$(missing "$dir/set" | grep -cE '^(libmicrohttpd|libsqlite3|libcjson)\.so')" == 3
direct=$(awk -F'\t' 'FILENAME == ARGV[1] { inbase[$1] = 1; next } FILENAME == ARGV[2] { listed[$1] = 1; next }
    ($3 in listed) && !($3 in inbase) { print $3 }' "$dir/base" "$dir/runtime" "$dir/owners" | sort -u)
check "the check has listed packages to drop (libmicrohttpd12 at least)" grep -qx libmicrohttpd12 <<<"$direct"
for p in $direct; do
    closure $(grep -vx "$p" "$dir/runtime") | sort -u >"$dir/set"
    if grep -qx "$p" "$dir/set"; then
        check "without $p listed, the rest still pulls it in, and nothing more is missing" \
            test "$(missing "$dir/set")" == "$(missing "$dir/provided")"
    else
        check "without $p a library of it is missing" \
            grep -q "package $p)" <(missing "$dir/set")
    fi
done
echo "test_runtime_deps: $(wc -l <"$dir/owners") libraries from ${#objs[@]} objects; runtime closure" \
    "$(wc -l <"$dir/provided") packages, base $(wc -l <"$dir/base"); dropped in turn:" $direct
echo "test_runtime_deps: $pass passed, $fail failed"
[[ $fail == 0 ]]
