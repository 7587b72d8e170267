#!/usr/bin/env bash
# Cross-builds the robot for the Pi (aarch64) and runs it with --sim under qemu-aarch64 for a
# few seconds, while the host's `stoch-operator watch` confirms that its telemetry arrives.
set -euo pipefail
watch_bin="${1:-target/release/stoch-operator}"
./deploy/build-pi.sh aarch64
pi_bin=target/aarch64-unknown-linux-gnu/release/stoch-robot
file "$pi_bin" | grep -q "ARM aarch64" || { echo "FAILED: $pi_bin is not an aarch64 binary" >&2; exit 1; }
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
log=$(mktemp)
qemu-aarch64 -L /usr/aarch64-linux-gnu "$pi_bin" --sim --no-realtime --robot-id pi-under-qemu \
  --listen "tcp/127.0.0.1:$port" >"$log" 2>&1 &
robot=$!
trap 'kill "$robot" 2>/dev/null || true; rm -f "$log"' EXIT
out=$(mktemp)
"$watch_bin" watch --connect "tcp/127.0.0.1:$port" --robot pi-under-qemu --timeout 20 \
  --count 20 --seconds 30 loop status joints >"$out"
head -3 "$out" | cut -c1-150
lines=$(wc -l < "$out")
[ "$lines" -ge 20 ] || { echo "FAILED: only $lines telemetry messages from the aarch64 robot" >&2; cat "$log" >&2; exit 1; }
kill -TERM "$robot"
wait "$robot" || { echo "FAILED: the aarch64 robot did not exit cleanly" >&2; cat "$log" >&2; exit 1; }
echo "ok: the aarch64 robot ran under qemu and the host received $lines telemetry messages"
