#!/usr/bin/env bash
# Builds the robot for the Raspberry Pi: ./deploy/build-pi.sh [aarch64|armv7]
# aarch64 is 64-bit Raspberry Pi OS (the default); armv7 is 32-bit. The linkers are set in
# .cargo/config.toml; this installs what the build needs if it is missing (Debian/Ubuntu).
# The release profile strips the binary (no symbols, no debug info), so what install.sh copies is
# what runs. To profile on the Pi, run `cargo build --profile profiling -p stoch-robot --target
# <target>` instead (target/<target>/profiling/; BENCHMARKS.md, Profiling).
set -euo pipefail
cd "$(dirname "$0")/.."
arch="${1:-aarch64}"
case "$arch" in
  aarch64) target=aarch64-unknown-linux-gnu; gcc=gcc-aarch64-linux-gnu; linker=aarch64-linux-gnu-gcc ;;
  armv7) target=armv7-unknown-linux-gnueabihf; gcc=gcc-arm-linux-gnueabihf; linker=arm-linux-gnueabihf-gcc ;;
  *) echo "unknown architecture '$arch': use aarch64 (64-bit Raspberry Pi OS) or armv7 (32-bit)" >&2; exit 2 ;;
esac
rustup target list --installed | grep -qx "$target" || rustup target add "$target"
if ! command -v "$linker" >/dev/null; then
  echo "installing $gcc for the linker" >&2
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -qq && $sudo apt-get install -y -qq "$gcc"
fi
cargo build --release -p stoch-robot --target "$target"
echo "built target/$target/release/stoch-robot ($(du -h "target/$target/release/stoch-robot" | cut -f1), stripped)"
