#!/usr/bin/env bash
# SPDX-License-Identifier: MIT OR Apache-2.0
# Builds the C firmware (mps2-an386, Cortex-M4F) with arm-none-eabi-gcc and newlib's semihosting
# (rdimon) against the thumbv7em-none-eabihf libgranbed.a.
#   firmware/c/build.sh LIBGRANBED_A OUT_ELF
# The archive comes from `cargo build -p granbed-ffi --release --target thumbv7em-none-eabihf`.
# Run: qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic \
#        -semihosting-config enable=on,target=native -kernel OUT_ELF
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
lib="$1"; out="$2"
arm-none-eabi-gcc -std=c99 -Os -Wall -Wextra -Werror -ffunction-sections -fdata-sections \
  -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 \
  --specs=nano.specs --specs=rdimon.specs -Wl,--gc-sections -Wl,--no-warn-rwx-segments -Wl,--no-warn-execstack \
  -T "$here/mps2-an386.ld" -I "$here/../../include" \
  "$here/startup.c" "$here/main.c" "$lib" -o "$out"
