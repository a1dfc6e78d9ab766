#!/usr/bin/env bash
# test_load.sh HANDPOSE [SECONDS] - the load proof in the suite: builds a database with a small
# tree (all 130 views, the tree over two of them) and runs tests/bench/load.sh on it: wrk with 64
# connections for SECONDS (default 60) on GET /render and POST /estimate, failing on any error or
# non-2xx answer and on resident memory changing by more than 10% between the warm-up and the
# end. No timing is asserted (the machine is shared); the figures go to the log.
set -u
hp=${1:?usage: test_load.sh HANDPOSE [SECONDS]}
secs=${2:-60}
here=$(cd "$(dirname "$0")" && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$hp" build --out "$dir/h.db" --index-views 2 --index-stride 20 >/dev/null 2>&1 ||
  { echo "test_load: build failed" >&2; exit 1; }
bash "$here/../../bench/load.sh" "$hp" "$dir/h.db" "$secs"
