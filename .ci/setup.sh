#!/usr/bin/env bash
# SPDX-License-Identifier: MIT OR Apache-2.0
# Installs what granbed's tests and checks need on a fresh machine of this kind (Debian 12,
# rustup stable, root). Idempotent: a cheap no-op when everything is present.
# Sourced by .ci/run and by the README's test command.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
log()  { printf '[setup] %s\n' "$*"; }
warn() { printf '[setup] WARN: %s\n' "$*" >&2; }
have() { command -v "$1" >/dev/null 2>&1; }

# Rust cross targets for the bare-metal builds (about 5 s each when missing).
GB_HAVE_THUMB=1
for t in thumbv7em-none-eabihf thumbv7m-none-eabi; do
  if ! rustup target list --installed 2>/dev/null | grep -qx "$t"; then
    log "rustup target add $t"
    rustup target add "$t" >/dev/null 2>&1 || { warn "could not install $t: bare-metal builds will be skipped"; GB_HAVE_THUMB=0; }
  fi
done
export GB_HAVE_THUMB
# llvm-size for the firmware code-size check (about 7 s when missing).
rustup component list --installed 2>/dev/null | grep -q '^llvm-tools' || rustup component add llvm-tools >/dev/null 2>&1 || warn "llvm-tools not installed: code-size check will fail"

# Debian packages the C/C++/Fortran driver tests need.
req=()
have gfortran || req+=(gfortran)
have g++      || req+=(g++)
have gcc      || req+=(gcc)
have make     || req+=(make)
have qemu-system-arm || req+=(qemu-system-arm)   # firmware determinism test (kernel/tests/firmware_qemu.rs)
# The C firmware (firmware/c): arm-none-eabi-gcc 12 and newlib with rdimon semihosting (~800 MB).
have arm-none-eabi-gcc || req+=(gcc-arm-none-eabi)
dpkg-query -W -f='${Status}' libnewlib-arm-none-eabi 2>/dev/null | grep -q 'ok installed' || req+=(libnewlib-arm-none-eabi)
if (( ${#req[@]} )); then
  log "apt-get install ${req[*]}"
  apt-get update -qq >/dev/null
  apt-get install -y -qq --no-install-recommends "${req[@]}" >/dev/null
fi
# Miri on the image's nightly (component add ~5 s; first sysroot ~2 min, fetched from crates.io).
GB_HAVE_MIRI=0
if rustup toolchain list | grep -q '^nightly'; then
  if rustup +nightly component list --installed 2>/dev/null | grep -q '^miri' \
     || rustup component add --toolchain nightly miri rust-src >/dev/null 2>&1; then
    cargo +nightly miri setup >/dev/null 2>&1 && GB_HAVE_MIRI=1 || warn "cargo miri setup failed"
  else warn "rustup component add miri failed"; fi
else warn "no nightly toolchain: Miri skipped"; fi
export GB_HAVE_MIRI
log "done"
