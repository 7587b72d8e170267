#!/usr/bin/env bash
# Installs the robot on a Raspberry Pi over ssh and enables the service:
#   ./deploy/install.sh [--secure usrpwd|mtls] pi@stoch.local [aarch64|armv7] [robot.toml]
# It builds the binary (deploy/build-pi.sh), copies the binary, the configuration (the commented
# default unless you pass one; an existing /etc/stoch/robot.toml is kept) and the systemd unit,
# creates the `stoch` user in the i2c, spi and gpio groups, and starts the service.
#
# Without --secure the robot keeps the default: no authentication, listening on the Pi's
# loopback only (nobody on the network can reach it). With --secure it listens on every interface
# and only authenticated operators may command it (the README's Security section):
#   --secure usrpwd  user/password with the access-control list (deploy/zenoh/robot-usrpwd-acl.json5).
#                    Passwords for `operator` (commands) and `viewer` (reads) are generated here,
#                    installed on the Pi readable by the robot only, and printed once: keep them.
#                    The link is authenticated, not encrypted.
#   --secure mtls    mutual TLS with the access-control list (deploy/zenoh/robot-mtls.json5): a CA,
#                    the robot's certificate (for HOST) and `operator` and `viewer` client
#                    certificates are made with `stoch-operator gen-certs` into
#                    deploy/certs-<host>/ on this machine; the Pi gets the CA and its own pair.
# The secure listener is set by a systemd drop-in (stoch-robot.service.d/secure.conf), so
# /etc/stoch/robot.toml needs no edit; remove the drop-in to go back to loopback only.
set -euo pipefail
cd "$(dirname "$0")/.."

secure=""
if [ "${1:-}" = "--secure" ]; then
  secure="${2:?--secure needs usrpwd or mtls}"
  shift 2
fi
case "$secure" in
  ""|usrpwd|mtls) ;;
  *) echo "unknown --secure variant '$secure': use usrpwd or mtls" >&2; exit 2 ;;
esac
host="${1:?usage: deploy/install.sh [--secure usrpwd|mtls] USER@HOST [aarch64|armv7] [robot.toml]}"
arch="${2:-aarch64}"
config="${3:-robot/default-config.toml}"
case "$arch" in
  aarch64) target=aarch64-unknown-linux-gnu ;;
  armv7) target=armv7-unknown-linux-gnueabihf ;;
  *) echo "unknown architecture '$arch'" >&2; exit 2 ;;
esac
robot_host="${host#*@}"

./deploy/build-pi.sh "$arch"
staging=$(ssh "$host" mktemp -d)
scp "target/$target/release/stoch-robot" "$config" deploy/systemd/stoch-robot.service \
  deploy/zenoh/robot-usrpwd-acl.json5 deploy/zenoh/robot-mtls.json5 "$host:$staging/"

case "$secure" in
  usrpwd)
    # 24 random bytes each, base64: long enough, and no ':' (the dictionary's separator).
    operator_password=$(head -c 24 /dev/urandom | base64 | tr -d '\n/+=')
    viewer_password=$(head -c 24 /dev/urandom | base64 | tr -d '\n/+=')
    printf 'operator:%s\nviewer:%s\n' "$operator_password" "$viewer_password" \
      | ssh "$host" "umask 077 && cat > $staging/credentials"
    ;;
  mtls)
    certs="deploy/certs-$robot_host"
    if [ ! -e "$certs/ca.pem" ]; then
      cargo run --release -q -p stoch-operator -- gen-certs "$certs" --robot-host "$robot_host" \
        --operator-cert operator --viewer-cert viewer
    fi
    scp "$certs/ca.pem" "$certs/robot.pem" "$certs/robot.key" "$host:$staging/"
    ;;
esac

ssh "$host" sudo bash -s "$staging" "$(basename "$config")" "$secure" <<'REMOTE'
set -euo pipefail
staging="$1"; config="$2"; secure="$3"
id stoch >/dev/null 2>&1 || useradd --system --no-create-home --groups i2c,spi,gpio stoch
install -m 755 "$staging/stoch-robot" /usr/local/bin/stoch-robot
install -d -m 755 /etc/stoch
[ -e /etc/stoch/robot.toml ] || install -m 644 "$staging/$config" /etc/stoch/robot.toml
install -m 644 "$staging/stoch-robot.service" /etc/systemd/system/stoch-robot.service
dropin=/etc/systemd/system/stoch-robot.service.d
base="/usr/local/bin/stoch-robot --hardware pi --config /etc/stoch/robot.toml"
case "$secure" in
  usrpwd)
    install -d -m 750 -g stoch /etc/stoch/zenoh
    install -m 600 -o stoch -g stoch "$staging/credentials" /etc/stoch/zenoh/credentials
    install -m 644 "$staging/robot-usrpwd-acl.json5" /etc/stoch/zenoh/robot-usrpwd-acl.json5
    install -d -m 755 "$dropin"
    printf '[Service]\nExecStart=\nExecStart=%s --zenoh-config %s --listen tcp/0.0.0.0:7447\n' \
      "$base" /etc/stoch/zenoh/robot-usrpwd-acl.json5 > "$dropin/secure.conf"
    ;;
  mtls)
    install -d -m 750 -g stoch /etc/stoch/certs /etc/stoch/zenoh
    install -m 644 "$staging/ca.pem" "$staging/robot.pem" /etc/stoch/certs/
    install -m 600 -o stoch -g stoch "$staging/robot.key" /etc/stoch/certs/robot.key
    install -m 644 "$staging/robot-mtls.json5" /etc/stoch/zenoh/robot-mtls.json5
    install -d -m 755 "$dropin"
    printf '[Service]\nExecStart=\nExecStart=%s --zenoh-config %s --listen tls/0.0.0.0:7447 --listen tcp/0.0.0.0:7448\n' \
      "$base" /etc/stoch/zenoh/robot-mtls.json5 > "$dropin/secure.conf"
    ;;
esac
rm -rf "$staging"
systemctl daemon-reload
systemctl enable stoch-robot.service
systemctl restart stoch-robot.service
systemctl --no-pager --lines=5 status stoch-robot.service || true
REMOTE

case "$secure" in
  usrpwd)
    echo "installed with user/password authentication; these passwords are shown only now:"
    echo "  operator (may command): $operator_password"
    echo "  viewer   (may only read): $viewer_password"
    echo "drive it with: stoch-operator --connect tcp/$robot_host:7447 --user operator --password <operator password>"
    ;;
  mtls)
    echo "installed with mutual TLS; client certificates are in deploy/certs-$robot_host/ (keep the .key files private)"
    echo "drive it with: stoch-operator --connect tls/$robot_host:7447 --tls-ca deploy/certs-$robot_host/ca.pem" \
      "--tls-cert deploy/certs-$robot_host/operator.pem --tls-key deploy/certs-$robot_host/operator.key"
    ;;
  *)
    echo "installed listening on the Pi's loopback only (no authentication);" \
      "re-run with --secure usrpwd or --secure mtls to accept operators over the network"
    ;;
esac
echo "follow the log with: ssh $host journalctl -fu stoch-robot"
