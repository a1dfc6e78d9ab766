#!/bin/sh
# prefix_syms.sh IN.a OUT.a: copies a static library with every global symbol it defines renamed
# hpbase_NAME (definitions and the library's own references alike), so a baseline build of the
# renderer links into one program beside the current one (bench_pose --ab).
set -eu
nm -g --defined-only "$1" | awk 'NF == 3 { print $3 " hpbase_" $3 }' | sort -u > "$2.syms"
objcopy --redefine-syms="$2.syms" "$1" "$2.tmp"
mv "$2.tmp" "$2"
