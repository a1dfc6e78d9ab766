#!/usr/bin/env bash
# check_report.sh HANDPOSE OUTDIR MODE - runs `handpose bench report --MODE --out OUTDIR` and
# checks the report: every section present, every table row filled (no empty, nan or inf cell),
# every plot it names written as a complete SVG with plotted points, and its own run time stated.
set -euo pipefail
hp=$1 out=$2 mode=$3
rm -rf "$out"
"$hp" bench report "--$mode" --out "$out"
md=$out/report.md
fail() { echo "check_report: $*" >&2; exit 1; }
[ -s "$md" ] || fail "no report.md"
for s in "## 1. Renderer accuracy" "## 2. Pose error" "## 3. Space against time" "## 4. Scaling"; do
  grep -qF "$s" "$md" || fail "section missing: $s"
done
grep -qE "This report took [0-9.]+ s in all" "$md" || fail "run time not stated"
grep -qE "^Machine: .*Date: " "$md" || fail "machine not described"
# the exact-area oracle of section 1: per-pixel coverage sums equal the polygons' shoelace area
chk=$(grep -oE "shoelace area to [0-9.e+-]+" "$md" | awk '{print $4}')
awk -v c="$chk" 'BEGIN { exit (c != "" && c + 0 < 1e-6) ? 0 : 1 }' || fail "coverage check $chk"
# table rows: every cell non-empty and numeric results finite
rows=$(grep -c '^| ' "$md")
[ "$rows" -ge 30 ] || fail "only $rows table rows"
bad=$(grep '^| ' "$md" | grep -v '^|---' | awk -F'|' '{for (i = 2; i < NF; i++) { c = $i; gsub(/ /, "", c);
  if (c == "" || c == "-" || tolower(c) ~ /nan|inf/) { print NR": "$0; break } } }')
[ -z "$bad" ] || fail "unfilled cells: $bad"
# each table: header, separator and at least one row
awk '/^\|---/ { sep = NR } /^\| / && sep && NR == sep + 1 { ok++ } END { exit ok >= 6 ? 0 : 1 }' "$md" \
  || fail "a table has no rows"
# plots: every one named is written, well formed, with points and labelled axes
plots=$(grep -oE '\]\([a-z_]+\.svg\)' "$md" | tr -d '()]')
[ "$(echo "$plots" | wc -l)" -ge 7 ] || fail "fewer than 7 plots named"
for p in $plots; do
  f=$out/$p
  [ -s "$f" ] || fail "plot $p not written"
  head -c 5 "$f" | grep -q '<svg' || fail "$p is not SVG"
  tail -n 1 "$f" | grep -q '</svg>' || fail "$p is truncated"
  [ "$(grep -c '<circle' "$f")" -ge 2 ] || fail "$p has fewer than 2 points"
  grep -qE '\((us|ms|MB|deg|%)\)|\(%\)|poses|curves' "$f" || fail "$p has no units on its axes"
done
echo "check_report: $rows table rows, $(echo "$plots" | wc -l) plots, all filled"
