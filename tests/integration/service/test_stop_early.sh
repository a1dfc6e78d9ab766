#!/usr/bin/env bash
# test_stop_early.sh HANDPOSE - SIGTERM or SIGINT sent to `handpose serve` while it still loads its
# database is kept (both are blocked from before the load) and drains the service as soon as it
# serves: exit 0, never killed by the signal. As a container's PID 1 (a new PID namespace, where
# unshare can make one), the signal had been ignored outright and `docker stop` waited out its
# grace period; there it must stop within a few seconds too.
set -u
hp=$1
dir=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done; rm -rf "$dir"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*" >&2; }
"$hp" build --out "$dir/h.db" --views 4 --index-stride 50 >/dev/null 2>&1 || bad build

# Waits (up to 10 s) until process $1 runs handpose (the shell's fork may block signals for a
# moment) and its main thread blocks SIGINT and SIGTERM (bits 2 and 15 of SigBlk): from then on
# a stop must not be lost. The load that follows takes a fifth of a second or more.
wait_blocked() {
  local mask
  for _ in $(seq 1000); do
    if [[ $(cat "/proc/$1/comm" 2>/dev/null) == handpose ]]; then
      mask=$(sed -n 's/^SigBlk:\t*//p' "/proc/$1/status" 2>/dev/null)
      [[ -n $mask ]] && (((16#$mask & 16#4002) == 16#4002)) && return 0
    fi
    sleep 0.005
  done
  return 1
}

# stop SIGNAL: a server stopped as soon as its signals are blocked exits 0 after draining.
stop() {
  "$hp" serve --db "$dir/h.db" --listen 127.0.0.1:0 --threads 2 2>"$dir/log.$1" &
  local pid=$!
  pids+=("$pid")
  wait_blocked "$pid" && ok || bad "$1: SIGINT and SIGTERM never blocked during start-up"
  kill "-$1" "$pid"
  grep -q listening "$dir/log.$1" && bad "$1: sent only after the server was listening" || ok
  local rc=99
  for _ in $(seq 100); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  if kill -0 "$pid" 2>/dev/null; then
    bad "$1: still running 10 s after the signal"
  else
    wait "$pid"
    rc=$?
  fi
  ((rc == 0)) && ok || bad "$1 during start-up: exit $rc (killed by the signal if 128+): $(cat "$dir/log.$1")"
  grep -q "$1 received, draining" "$dir/log.$1" && ok || bad "$1: no drain: $(cat "$dir/log.$1")"
}
stop TERM
stop INT

# As PID 1 of a new PID namespace (the container's case): SIGTERM during start-up stops it.
if unshare -fp true 2>/dev/null; then
  unshare -fp --kill-child "$hp" serve --db "$dir/h.db" --listen 127.0.0.1:0 --threads 2 2>"$dir/log.pid1" &
  outer=$!
  pids+=("$outer")
  inner=
  for _ in $(seq 200); do
    inner=$(pgrep -P "$outer" | head -1)
    [[ -n $inner ]] && break
    sleep 0.01
  done
  [[ -n $inner ]] && wait_blocked "$inner" && ok || bad "PID 1: the server never blocked its signals"
  [[ -n $inner ]] && kill -TERM "$inner"
  for _ in $(seq 100); do
    kill -0 "$outer" 2>/dev/null || break
    sleep 0.1
  done
  kill -0 "$outer" 2>/dev/null && bad "PID 1: still running 10 s after SIGTERM" || ok
  grep -q "SIGTERM received, draining" "$dir/log.pid1" && ok || bad "PID 1: no drain: $(cat "$dir/log.pid1")"
else
  echo "test_stop_early: unshare cannot make a PID namespace here; the PID 1 case was not run"
fi

echo "stop_early: $pass passed, $fail failed"
((fail == 0))
