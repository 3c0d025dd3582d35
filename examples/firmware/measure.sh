#!/usr/bin/env bash
# Prints the firmware figures of README.md (and of benches/README.md, section "Firmware"):
#   1. flash and static RAM of the demo image without any controller and with each one
#      (llvm-size, Berkeley format; SIZE=arm-none-eabi-size or rust-size work as well);
#   2. the stack one `step` call uses, by painting the stack (the `measure` image);
#   3. the instructions one `step` call executes, counted in QEMU's execution log
#      (-singlestep -d exec,nochain: one line per executed instruction).
# Needs: rustup target thumbv7em-none-eabihf, qemu-system-arm, and llvm-size, llvm-readelf,
# llvm-objdump (Debian package `llvm`).
# Usage: bash examples/firmware/measure.sh [--write]   (from anywhere; about 15 s warm)
#   --write: also write the tables to docs/measured/firmware.md (the figures the READMEs cite).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
write=0
if [ "${1:-}" = --write ]; then write=1; fi
md="$(mktemp)"
trap 'rm -f "$md"' EXIT
tdir="$root/target/firmware"
elf="$tdir/thumbv7em-none-eabihf/release"
size="${SIZE:-llvm-size}"

build() {
  cargo build --quiet --release --manifest-path "$here/Cargo.toml" \
    --target thumbv7em-none-eabihf --target-dir "$tdir" "$@"
}
qemu() {
  timeout 300 qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -display none -monitor none \
    -serial none -semihosting-config enable=on,target=native "$@"
}

echo "== 1. demo image (bytes): flash = text + data, static RAM = data + bss (stack not included)"
printf '%-16s %7s %6s %6s %7s %7s %11s %9s\n' features text data bss flash ram "+flash" "+ram"
{
  echo "## Flash and static RAM"
  echo
  echo "\`llvm-size\` of the \`demo\` image (bytes) built with no controller and with each one; flash ="
  echo "text + data, RAM = data + bss (stack not included)."
  echo
  echo "| features | text | data | bss | flash | RAM | + flash | + RAM |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|"
} >> "$md"
base_flash=0
base_ram=0
for f in none arc arrc dtrc arc,arrc,dtrc; do
  if [ "$f" = none ]; then build --bin demo --no-default-features
  else build --bin demo --no-default-features --features "$f"; fi
  read -r text data bss _ < <("$size" "$elf/demo" | tail -n 1)
  flash=$((text + data))
  ram=$((data + bss))
  if [ "$f" = none ]; then base_flash=$flash; base_ram=$ram; fi
  printf '%-16s %7d %6d %6d %7d %7d %11s %9s\n' "$f" "$text" "$data" "$bss" "$flash" "$ram" \
    "+$((flash - base_flash))" "+$((ram - base_ram))"
  echo "| \`$f\` | $text | $data | $bss | $flash | $ram | +$((flash - base_flash)) | +$((ram - base_ram)) |" >> "$md"
done
echo "-- hard float: FP build attributes and single-precision FPU instructions of the full demo"
attrs="$(llvm-readelf -A "$elf/demo" | awk '/TagName:/ { t = $2 } /Description:/ && t ~ /^(FP_arch|ABI_HardFP_use|ABI_VFP_args|ABI_FP_denormal)$/ { sub(/^ *Description: /, ""); print "  " t ": " $0; t = "" }')"
fpu="$(llvm-objdump -d --no-show-raw-insn "$elf/demo" | grep -cE $'\tv(add|sub|mul|div|sqrt|fma|fms|mla|mls|neg|abs|cmp|cmpe)\\.f32')"
echo "$attrs"
echo "f32 FPU instructions (vadd/vsub/vmul/vdiv/vsqrt/vfma/vmla/vcmp .f32): $fpu"
{
  echo
  echo "Hard float, from \`llvm-readelf -A\` of the full demo:" \
    "$(echo "$attrs" | sed 's/^  //' | sed 's/^\(.*\): \(.*\)$/`\1: \2`/' | paste -sd, - | sed 's/,/, /g');" \
    "$fpu single-precision FPU instructions."
  echo
  echo "## Stack of one step"
  echo
  echo "The \`measure\` image paints 8 KiB below the caller's SP and reports the lowest word one"
  echo "\`step\` call changed, over 100 calls (bytes)."
  echo
  echo "| controller | min | max |"
  echo "|---|---:|---:|"
} >> "$md"

echo "== 2. stack of one step (bytes below the caller's SP written by the call, painted 8 KiB)"
build --bin measure
qemu -kernel "$elf/measure" | grep -E '^(measure|stack)' | tee "$md.stack"
awk '$1 == "stack" { split($4, a, "="); split($5, b, "="); print "| " $2 " | " b[2] " | " a[2] " |" }' \
  "$md.stack" >> "$md"
rm -f "$md.stack"
{
  echo
  echo "## Instructions per step"
  echo
  echo "Instructions executed by one \`step\` call, counted in QEMU's execution log (TCG, one"
  echo "instruction per block: \`-singlestep -d exec,nochain\`) between two probe functions, over 100"
  echo "consecutive samples of the replay inputs; about 5 of them are the call itself. An instruction"
  echo "count, not cycles (QEMU is not cycle-accurate)."
  echo
  echo "| controller | steps | min | mean | max | max / 16 800-cycle budget |"
  echo "|---|---:|---:|---:|---:|---:|"
} >> "$md"

echo "== 3. instructions per step (QEMU TCG, one instruction per block, exec log; includes the"
echo "      ~5 instructions of the call through a function pointer between the probes)"
fifo="$(mktemp -u)"
mkfifo "$fifo"
trap 'rm -f "$fifo" "$md"' EXIT
qemu -singlestep -d exec,nochain -D "$fifo" -kernel "$elf/measure" >/dev/null &
awk '
  /^Trace/ {
    sym = $NF
    if (sym ~ /^arrc_probe_(arc|arrc|dtrc)$/) { cur = substr(sym, 12); n = 0; on = 1; next }
    if (sym == "arrc_probe_end") {
      if (on) {
        c[cur]++; s[cur] += n
        if (!(cur in lo) || n < lo[cur]) lo[cur] = n
        if (n > hi[cur]) hi[cur] = n
      }
      on = 0; next
    }
    if (on) n++
  }
  END {
    printf "%-6s %6s %8s %8s %8s %22s\n", "ctrl", "steps", "min", "mean", "max", "max / 16 800 budget"
    split("arc arrc dtrc", k, " ")
    for (i = 1; i <= 3; i++) {
      x = k[i]
      if (c[x] > 0) {
        printf "%-6s %6d %8d %8.0f %8d %21.1f%%\n", x, c[x], lo[x], s[x] / c[x], hi[x], 100 * hi[x] / 16800
        printf "| %s | %d | %d | %.0f | %d | %.1f %% |\n", x, c[x], lo[x], s[x] / c[x], hi[x], 100 * hi[x] / 16800 >> md
      }
    }
  }' md="$md" "$fifo"
wait
if [ "$write" = 1 ]; then
  out="$root/docs/measured/firmware.md"
  {
    echo "# Firmware figures"
    echo
    echo "Written by \`bash examples/firmware/measure.sh --write\` (method:"
    echo "[examples/firmware/README.md](../../examples/firmware/README.md#figures)); $(rustc --version | cut -d' ' -f1-2),"
    echo "release profile with fat LTO and \`opt-level = 3\`, $(qemu-system-arm --version | head -n 1 | sed 's/ (.*//')."
    echo "Run the script again after a change to arrc-core or to the firmware, and commit the result."
    echo
    cat "$md"
  } > "$out"
  echo "wrote $out"
fi
