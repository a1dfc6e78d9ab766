#!/usr/bin/env bash
# Installs the Debian packages named in the given lists (docker/packages/*.txt), only those missing.
# Used by the README's commands, .ci/run and the Dockerfile, so all three install the same lists.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
want=()
for list in "$@"; do
  while read -r pkg; do
    [[ -z "$pkg" || "$pkg" == \#* ]] && continue
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed' || want+=("$pkg")
  done <"$here/packages/$list.txt"
done
if ((${#want[@]})); then
  echo "install-deps: installing ${want[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${want[@]}" >/dev/null
fi
