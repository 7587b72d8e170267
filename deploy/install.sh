#!/usr/bin/env bash
# Installs the robot on a Raspberry Pi over ssh and enables the service:
#   ./deploy/install.sh pi@stoch.local [aarch64|armv7] [robot.toml]
# It builds the binary (deploy/build-pi.sh), copies the binary, the configuration (the commented
# default unless you pass one; an existing /etc/stoch/robot.toml is kept) and the systemd unit,
# creates the `stoch` user in the i2c, spi and gpio groups, and starts the service.
set -euo pipefail
cd "$(dirname "$0")/.."
host="${1:?usage: deploy/install.sh USER@HOST [aarch64|armv7] [robot.toml]}"
arch="${2:-aarch64}"
config="${3:-robot/default-config.toml}"
case "$arch" in
  aarch64) target=aarch64-unknown-linux-gnu ;;
  armv7) target=armv7-unknown-linux-gnueabihf ;;
  *) echo "unknown architecture '$arch'" >&2; exit 2 ;;
esac
./deploy/build-pi.sh "$arch"
staging=$(ssh "$host" mktemp -d)
scp "target/$target/release/stoch-robot" "$config" deploy/systemd/stoch-robot.service "$host:$staging/"
ssh "$host" sudo bash -s "$staging" "$(basename "$config")" <<'REMOTE'
set -euo pipefail
staging="$1"; config="$2"
id stoch >/dev/null 2>&1 || useradd --system --no-create-home --groups i2c,spi,gpio stoch
install -m 755 "$staging/stoch-robot" /usr/local/bin/stoch-robot
install -d -m 755 /etc/stoch
[ -e /etc/stoch/robot.toml ] || install -m 644 "$staging/$config" /etc/stoch/robot.toml
install -m 644 "$staging/stoch-robot.service" /etc/systemd/system/stoch-robot.service
rm -rf "$staging"
systemctl daemon-reload
systemctl enable --now stoch-robot.service
systemctl --no-pager --lines=5 status stoch-robot.service || true
REMOTE
echo "installed; follow the log with: ssh $host journalctl -fu stoch-robot"
