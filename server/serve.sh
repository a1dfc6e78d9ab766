#!/usr/bin/env bash
# Installs what is missing, builds handpose, builds the default database (once) and serves it on
# http://127.0.0.1:8080. This is the README's first command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash docker/install-deps.sh build
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release -DHP_TESTS=OFF >/dev/null
cmake --build build/release -j"$(nproc)"
bin=build/release/server/handpose
if [[ ! -x $bin ]] || ! "$bin" serve --help >/dev/null 2>&1; then
  echo "serve.sh: this build has no 'handpose serve' yet (see README, Status); built: build/release" >&2
  exit 1
fi
# a missing database, or one of an older format, is (re)built
"$bin" stats --db hand.db >/dev/null 2>&1 || "$bin" build --out hand.db
exec "$bin" serve --db hand.db --listen "${HP_LISTEN:-127.0.0.1:8080}"
