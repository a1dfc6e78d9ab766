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
# A tree over every tenth pose: its load gives a start-up window of a fifth of a second or more.
"$hp" build --out "$dir/h.db" --views 4 --index-stride 10 >/dev/null 2>&1 || bad build

# The polls below use builtins only (no fork per poll), so a loaded machine still samples the
# window many times; a read with a timeout on a pipe that never gets data is the pause.
exec {pause}<> <(:)

# Whether log $1 says the server is listening (a builtin read, no grep).
listening() {
  local text=
  read -r -d '' text <"$1"
  [[ $text == *listening* ]]
}

# wait_blocked PID LOG: waits (up to 10 s) until the process runs handpose (the shell's fork may
# block signals for a moment) and its main thread blocks SIGINT and SIGTERM (bits 2 and 15 of
# SigBlk): from then on a stop must not be lost. 0 then; 2 if the log says it listens first (a
# loaded machine can take the whole start-up between two polls: that says nothing about the
# server, try again); 1 if it never blocks them, or dies.
wait_blocked() {
  local comm key val mask end=$((SECONDS + 10))
  while ((SECONDS < end)); do
    comm=
    read -r comm 2>/dev/null <"/proc/$1/comm" || return 1
    if [[ $comm == handpose ]]; then
      mask=
      while IFS=$'\t' read -r key val; do
        [[ $key == SigBlk: ]] && mask=$val && break
      done 2>/dev/null <"/proc/$1/status"
      [[ -n $mask ]] && (((16#$mask & 16#4002) == 16#4002)) && ! listening "$2" && return 0
      listening "$2" && return 2
    fi
    read -r -t 0.001 -u "$pause" _
  done
  return 1
}

# start_once SIGNAL LOG: a server (pid in $spid) stopped by SIGNAL as soon as its signals are
# blocked; wait_blocked's code.
spid=
start_once() {
  "$hp" serve --db "$dir/h.db" --listen 127.0.0.1:0 --threads 2 2>"$2" &
  spid=$!
  pids=("$spid")
  wait_blocked "$spid" "$2" || return
  kill "-$1" "$spid"
}

# stop SIGNAL: a server stopped during its start-up exits 0 after draining.
stop() {
  local log=$dir/log.$1 rc=2
  for _ in 1 2 3 4 5; do
    start_once "$1" "$log"
    rc=$?
    ((rc == 2)) || break
    kill -KILL "$spid" 2>/dev/null
    wait "$spid" 2>/dev/null
  done
  if ((rc != 0)); then
    kill -KILL "$spid" 2>/dev/null
    ((rc == 1)) && bad "$1: SIGINT and SIGTERM never blocked during start-up: $(cat "$log")"
    ((rc == 2)) && bad "$1: five start-ups were over before the signal could go in"
    return
  fi
  ok
  rc=99
  for _ in $(seq 100); do
    kill -0 "$spid" 2>/dev/null || break
    sleep 0.1
  done
  if kill -0 "$spid" 2>/dev/null; then
    bad "$1: still running 10 s after the signal"
  else
    wait "$spid"
    rc=$?
  fi
  ((rc == 0)) && ok || bad "$1 during start-up: exit $rc (killed by the signal if 128+): $(cat "$log")"
  grep -q "$1 received, draining" "$log" && ok || bad "$1: no drain: $(cat "$log")"
}
stop TERM
stop INT

# As PID 1 of a new PID namespace (the container's case): SIGTERM during start-up stops it.
if unshare -fp true 2>/dev/null; then
  caught=2
  for _ in 1 2 3 4 5; do
    unshare -fp --kill-child "$hp" serve --db "$dir/h.db" --listen 127.0.0.1:0 --threads 2 2>"$dir/log.pid1" &
    outer=$!
    pids=("$outer")
    inner=
    for _ in $(seq 200); do
      inner=$(pgrep -P "$outer" | head -1)
      [[ -n $inner ]] && break
      sleep 0.01
    done
    caught=1
    if [[ -n $inner ]]; then
      wait_blocked "$inner" "$dir/log.pid1"
      caught=$?
    fi
    ((caught == 2)) || break
    kill -KILL "$outer" 2>/dev/null # the start-up was over first: try again
    wait "$outer" 2>/dev/null
  done
  ((caught == 0)) && kill -TERM "$inner"
  ((caught == 0)) && ok
  ((caught == 1)) && bad "PID 1: the server never blocked its signals: $(cat "$dir/log.pid1")"
  ((caught == 2)) && bad "PID 1: five start-ups were over before SIGTERM could go in"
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
