#!/usr/bin/env bash
# Cross build of the firmware for a bare-metal Cortex-M4 (soft-float ABI: an
# M4F runs it too) and checks of the image (ctest: firmware.cortex_m4_build).
#
#   1. cmake --preset cortex-m4 && cmake --build --preset cortex-m4: the
#      project's own aa_firmware and aa_lcmtypes_c targets, cross-compiled
#      with hal/cortex_m4/toolchain-arm-none-eabi.cmake, and the images
#      fw.elf, fw-selftest.elf (hal/cortex_m4) and fw-pil.elf (hal/pil), with
#      their .map files, in build/cortex-m4/;
#   2. prints the text/data/bss of fw.elf and the flash/RAM it takes;
#   3. checks that the image
#      - has no heap: no malloc/free/calloc/realloc (newlib or _r variants),
#        no _sbrk, no operator new/delete, and no live section of any library
#        member that provides them (fw.map);
#      - has no exception or RTTI support: no __cxa_*, personality routine,
#        _Unwind_*, typeinfo; no .ARM.extab and only [cantunwind] index entries;
#      - has no floating point: no VFP instruction in the firmware's own objects
#        (firmware/src), the boards' (hal/), or anywhere in the linked image;
#      - holds none of the reasons' texts (firmware/include/aa/fw/reasons.hpp):
#        the image sends codes, the host has the texts (docs/reasons.md);
#   4. boots fw-selftest.elf (fw.elf with selftest.cpp's main) on QEMU's
#      mps2-an386 Cortex-M4: init, 1000 SysTick-paced ticks, a go_to and a
#      stop through the command mailbox, their acks, telemetry, stack use.
#   Exits non-zero with a message naming the failed check.
#
# Usage: tools/build-cortex-m4.sh [OUT_DIR] [-DVAR=VALUE...]
#   OUT_DIR      default build/cortex-m4 (the preset's); another directory is
#                configured with the same preset (cmake --preset cortex-m4 -B OUT_DIR)
#   -DVAR=VALUE  passed to the configure step, e.g. -Dlcm_DIR=... (default:
#                LCM's CMake package in the .venv of tools/setup.sh)
# Idempotent: a second run rebuilds nothing and takes about a second.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$root/build/cortex-m4
defines=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    -D*) defines+=("$1"); shift ;;
    -*) echo "build-cortex-m4: unknown option '$1'" >&2; exit 2 ;;
    *) out=$1; shift ;;
  esac
done

fail() { echo "build-cortex-m4: FAIL: $*" >&2; exit 1; }
say() { printf '%s\n' "$*"; }

for tool in arm-none-eabi-g++ arm-none-eabi-ar arm-none-eabi-nm arm-none-eabi-objdump arm-none-eabi-readelf \
            arm-none-eabi-size cmake ninja qemu-system-arm; do
  command -v "$tool" >/dev/null ||
    fail "$tool not found (run tools/setup.sh: gcc-arm-none-eabi, qemu-system-arm, cmake, ninja-build)"
done

# ---- 1. Build --------------------------------------------------------------------
mkdir -p "$out"
out=$(cd "$out" && pwd)
log=$out/build.log
# A tree configured by the former stand-alone port project (its own source
# directory) cannot be reconfigured from the top level: start it afresh.
if [[ -f $out/CMakeCache.txt ]] && ! grep -qx "CMAKE_HOME_DIRECTORY:INTERNAL=$root" "$out/CMakeCache.txt"; then
  rm -rf "$out/CMakeCache.txt" "$out/CMakeFiles"
fi
# The toolchain's CPU flags reach the cache only at the first configure
# (CMAKE_CXX_FLAGS_INIT): a tree configured with other ones (the hard-float
# ABI before the soft-float one) starts afresh too.
cpu_flags=$(sed -n 's/^set(AA_CPU_FLAGS "\(.*\)")$/\1/p' "$root/hal/cortex_m4/toolchain-arm-none-eabi.cmake")
if [[ -f $out/CMakeCache.txt ]] && ! grep -qF "CMAKE_CXX_FLAGS:STRING=$cpu_flags" "$out/CMakeCache.txt"; then
  rm -rf "$out/CMakeCache.txt" "$out/CMakeFiles"
fi
if [[ $out == "$root/build/cortex-m4" ]]; then
  configure=(cmake --preset cortex-m4 "${defines[@]}")
  build=(cmake --build --preset cortex-m4)
else
  configure=(cmake --preset cortex-m4 -B "$out" "${defines[@]}")
  build=(cmake --build "$out")
fi
if ! (cd "$root" && "${configure[@]}" && "${build[@]}") >"$log" 2>&1; then
  cat "$log" >&2
  fail "cross build (arm-none-eabi-g++, Cortex-M4) did not compile or link; log: $log"
fi
elf=$out/fw.elf
map=$out/fw.map
[[ -f $elf && -f $map ]] || fail "no $elf / $map after the build"

# ---- 2. Sizes ------------------------------------------------------------------------
say "== Cortex-M4 image: $elf (map: $map)"
arm-none-eabi-size "$elf" | tee "$out/fw.size"
read -r text data bss _ < <(arm-none-eabi-size "$elf" | sed -n 2p)
symbols=$(arm-none-eabi-nm "$elf")
sym_value() {
  local hex
  hex=$(awk -v s="$1" '$3 == s { print $1 }' <<<"$symbols")
  [[ -n $hex ]] || fail "symbol $1 missing from $elf (linker script)"
  echo $((16#$hex))
}
stack=$(sym_value __stack_size)
region_size() {  # length of a MEMORY region, from the map's "Memory Configuration"
  local hex
  hex=$(awk -v r="$1" '/^Memory Configuration/ { p = 1 } p && $1 == r { print $3; exit }' "$map")
  [[ -n $hex ]] || fail "region $1 missing from $map"
  echo $((hex))
}
flash_size=$(region_size FLASH)
ram_size=$(region_size RAM)
flash=$((text + data))
ram=$((data + bss))
pct() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", 100 * a / b }'; }
say "SIZE text=$text data=$data bss=$bss: flash $flash B ($(pct $flash $flash_size) % of $((flash_size / 1024)) KiB)," \
    "RAM $ram B static + $stack B stack ($(pct $((ram + stack)) $ram_size) % of $((ram_size / 1024)) KiB)"
say "largest objects in RAM:"
arm-none-eabi-nm -C -S --size-sort -r "$elf" | awk '$3 ~ /^[bBdD]$/ && ++n <= 3' |
  while read -r _ size _ name; do printf '  %6d B  %s\n' "$((16#$size))" "$name"; done
say "largest stack frames of fw.elf (-fstack-usage at its link-time optimisation):"
cat "$out"/fw.elf.ltrans*.su | sort -t$'\t' -k2,2nr | awk 'NR <= 4' |
  awk -F'\t' '{ n = $1; sub(/^.*\//, "", n); printf "  %6d B  %s\n", $2, n }'

# ---- 3. Checks -------------------------------------------------------------------------
failed=0
check() {  # name, status (0 ok), detail
  if [[ $2 -eq 0 ]]; then say "check $1: ok ($3)"; else say "check $1: FAILED: $3" >&2; failed=1; fi
}
# The map's live part: input sections that made it into the image.
live_map=$(awk '/^Linker script and memory map/ { p = 1 } /^Cross Reference Table/ { p = 0 } p' "$map")
# Library members with a non-empty live section (last two fields: size, file).
members=$(awk '$NF ~ /\.a\(/ && $(NF-1) ~ /^0x0*[1-9a-f]/ {
                 f = $NF; sub(/^.*\//, "", f); print f }' <<<"$live_map" | sort -u)

# (1) No heap.
heap_re='^(malloc|free|calloc|realloc|reallocf|memalign|posix_memalign|aligned_alloc|valloc|pvalloc|_(malloc|free|calloc|realloc|memalign)_r|_sbrk|_sbrk_r|__malloc_.*|_Zn[wa].*|_Zd[la].*)$'
heap_syms=$(awk '{ print $NF }' <<<"$symbols" | grep -E "$heap_re" | sort -u | tr '\n' ' ' || true)
heap_members=$(grep -E '\((lib_a-)?(nano-)?(malloc|mallocr|freer|free|callocr|reallocr|sbrkr|sbrk|new_op.*|del_op.*)\.o\)' <<<"$members" | tr '\n' ' ' || true)
if [[ -z $heap_syms && -z $heap_members ]]; then
  libs=$(grep -E '^lib(c|c_nano|g|g_nano|m|gcc)\.a\(' <<<"$members" | tr '\n' ' ' | sed 's/ $//' || true)
  check no-heap 0 "no malloc/free/realloc/calloc, _sbrk or operator new/delete in the image; from the libraries only: $libs"
else
  check no-heap 1 "heap symbols in the image: ${heap_syms:-none}; heap library members: ${heap_members:-none} (see $map)"
fi

# (2) No exception handling or RTTI support.
eh_re='^(__cxa_.*|__gxx_personality_v0|__gcc_personality_v0|_Unwind_.*|__aeabi_unwind_cpp_pr[0-9]|_ZTI.*|_ZTS.*|_ZTVN10__cxxabiv1.*|__cxa_pure_virtual|_ZSt9terminatev)$'
eh_syms=$(awk '{ print $NF }' <<<"$symbols" | grep -E "$eh_re" | sort -u | tr '\n' ' ' || true)
extab=$(arm-none-eabi-readelf -S -W "$elf" | grep -c '\.ARM\.extab' || true)
exidx_total=$(arm-none-eabi-readelf -u "$elf" | grep -cE '^0x[0-9a-f]+ <' || true)
exidx_other=$(arm-none-eabi-readelf -u "$elf" | grep -E '^0x[0-9a-f]+ <' | grep -vc '\[cantunwind\]' || true)
if [[ -z $eh_syms && $extab -eq 0 && $exidx_other -eq 0 ]]; then
  check no-exceptions 0 "no __cxa_*, personality routine, _Unwind_* or typeinfo; no .ARM.extab; $exidx_total .ARM.exidx entries, all [cantunwind]"
else
  check no-exceptions 1 "symbols: ${eh_syms:-none}; .ARM.extab sections: $extab; unwindable .ARM.exidx entries: $exidx_other"
fi

# (3) No floating point: VFP/FPU instructions are the v* mnemonics of UAL.
vfp_in() {  # objdump -d of $1 -> "function: count" of functions with VFP instructions
  arm-none-eabi-objdump -d --no-show-raw-insn "$1" | awk -F'\t' '
    /^[0-9a-f]+ <.*>:$/ { fn = $0; sub(/^[0-9a-f]+ </, "", fn); sub(/>:$/, "", fn) }
    NF >= 2 && $2 ~ /^v[a-z]/ { n[fn]++ }
    END { for (f in n) print f ": " n[f] }'
}
fw_lib=$out/firmware/libaa_firmware.a
fw_objs=$(arm-none-eabi-ar t "$fw_lib" | wc -l)
fw_funcs=$(arm-none-eabi-objdump -d "$fw_lib" | grep -cE '^[0-9a-f]+ <.*>:$' || true)
vfp_fw=$(vfp_in "$fw_lib")
vfp_boards=
while IFS= read -r obj; do vfp_boards+=$(vfp_in "$obj"); done < <(find "$out/hal" -name '*.obj')
# In the image .rodata shares the flash output section with .text, so objdump
# also "disassembles" constant tables: only function symbols count there.
data_symbols=$(arm-none-eabi-readelf -sW "$elf" | awk '$4 == "OBJECT" { print $8 }')
vfp_image=$(vfp_in "$elf" | while IFS= read -r line; do
  grep -qxF "${line%%: *}" <<<"$data_symbols" || printf '%s\n' "$line"
done)
if [[ -z $vfp_fw && -z $vfp_boards && -z $vfp_image ]]; then
  check no-fpu 0 "0 VFP instructions in the $fw_funcs functions of firmware/src ($fw_objs objects), in the boards' objects (hal/), and in fw.elf"
else
  check no-fpu 1 "VFP instructions in firmware/src: [${vfp_fw//$'\n'/; }] boards: [${vfp_boards//$'\n'/; }] image: [${vfp_image//$'\n'/; }]"
fi

# (4) No reason texts: the image sends the codes of reasons.hpp, the host the
# texts. Every text of 8 characters or more must be absent from its flash.
texts=$(grep -o 'X([a-z0-9_]*, *"[^"]\{8,\}")' "$root/firmware/include/aa/fw/reasons.hpp" | sed 's/^X([a-z0-9_]*, *"//; s/")$//' | sort -u)
text_count=$(grep -c . <<<"$texts" || true)
image_strings=$(arm-none-eabi-objcopy -O binary -j .text "$elf" /dev/stdout | strings -n 8)
found=$(grep -Fxf <(printf '%s\n' "$texts") <<<"$image_strings" | head -3 | tr '\n' ';' || true)
if [[ $text_count -gt 100 && -z $found ]]; then
  check no-reason-texts 0 "none of the $text_count reason texts of reasons.hpp in fw.elf's flash (the host has them)"
else
  check no-reason-texts 1 "reason texts in the image: ${found:-none} (of $text_count found in reasons.hpp)"
fi

# ---- 4. Boot test on an emulated Cortex-M4 -------------------------------------------
# -icount with sleep=off: virtual time is instruction-driven and jumps ahead
# while the core sleeps in wfi, so 1000 ticks take a fraction of a second.
selftest=$out/fw-selftest.elf
qemu_log=$out/selftest.log
set +e
timeout 60 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -display none -monitor none -serial none \
  -icount shift=0,sleep=off -semihosting-config enable=on,target=native -kernel "$selftest" >"$qemu_log" 2>&1
qemu_rc=$?
set -e
sed 's/^/  /' "$qemu_log"
case $qemu_rc in
  0) check boot-qemu 0 "fw-selftest.elf on qemu-system-arm -M mps2-an386: all selftest checks passed" ;;
  124) check boot-qemu 1 "fw-selftest.elf did not finish within 60 s (hung or faulted; log $qemu_log)" ;;
  *) check boot-qemu 1 "fw-selftest.elf exited with status $qemu_rc (log $qemu_log)" ;;
esac

if [[ $failed -ne 0 ]]; then
  fail "Cortex-M4 image checks failed (see above)"
fi
say "PASS: firmware builds for Cortex-M4 without heap, exceptions, RTTI or floating point, and boots"
