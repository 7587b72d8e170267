#!/usr/bin/env bash
# Drives `stoch-operator demo` as a person would: under tmux, keys with send-keys, the screen
# read back with capture-pane. Checks that a gait change, a frequency step and stand take
# effect on the robot (the "in force" column), then quits and expects exit status 0.
set -euo pipefail
bin="${1:-target/release/stoch-operator}"
session="stoch-ci-demo-$$"
work=$(mktemp -d)
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
trap 'tmux kill-session -t "$session" 2>/dev/null || true; rm -rf "$work"' EXIT

tmux new-session -d -s "$session" -x 120 -y 40 "$bin demo --port $port --log-file $work/log; echo \$? > $work/exit; sleep 60"

screen() { tmux capture-pane -t "$session" -p; }
wait_for() { # wait_for DESCRIPTION REGEX [SECONDS]
  local what="$1" pattern="$2" limit="${3:-20}"
  for _ in $(seq $((limit * 10))); do
    if screen | grep -Eq "$pattern"; then echo "ok: $what"; return 0; fi
    sleep 0.1
  done
  echo "FAILED: $what (no /$pattern/ on the screen after ${limit}s):" >&2
  screen >&2
  echo "--- log ---" >&2; tail -20 "$work/log" >&2 || true
  exit 1
}

wait_for "dashboard connected to the simulated robot" "connected +telemetry"
wait_for "robot relaxed at start" "mode +- +relax"
tmux send-keys -t "$session" 3
wait_for "gait 3 (walk) in force" "gait +walk +walk"
tmux send-keys -t "$session" Up
wait_for "frequency step to 2.1 Hz in force" "frequency +2\.1 Hz +2\.1 Hz"
tmux send-keys -t "$session" Enter
wait_for "walking" "mode +walk +walk"
tmux send-keys -t "$session" Space
wait_for "stand in force" "mode +stand +stand" 30
screen
tmux send-keys -t "$session" q
for _ in $(seq 300); do [ -s "$work/exit" ] && break; sleep 0.1; done
status=$(cat "$work/exit" 2>/dev/null || echo "none")
[ "$status" = "0" ] || { echo "FAILED: the demo exited with status $status" >&2; exit 1; }
echo "ok: quit with q, exit status 0"
