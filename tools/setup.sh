#!/usr/bin/env bash
# One-shot, idempotent set-up used by both README commands (tools/run-sim and
# tools/run-tests). It installs only what is missing:
#   1. Debian packages (apt-get, non-interactive; as root, or prints the line)
#   2. the Python virtual environment .venv from requirements.txt (pinned)
#   3. the CMake configure of build/ against LCM's CMake package from .venv
# A second run with everything present takes a few seconds.
#
# Usage: tools/setup.sh [--preset NAME]   (default preset: "default")
set -euo pipefail

root_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
preset=default
while [[ $# -gt 0 ]]; do
  case "$1" in
    --preset) preset=$2; shift 2 ;;
    *) echo "setup.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done

log() { printf '[setup] %s\n' "$*" >&2; }

# ---- 1. Debian packages ------------------------------------------------------
apt_packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libgtest-dev libcli11-dev libtomlplusplus-dev
  nlohmann-json3-dev libbenchmark-dev libglib2.0-0
  python3 python3-venv default-jdk-headless default-jre
  xvfb x11-utils imagemagick iproute2 util-linux
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-dev qemu-system-arm
  clang libclang-rt-14-dev
  chromium
  libhamlib-utils prometheus
)

have_pkg() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q 'install ok installed'; }
# A tool already on PATH (a JDK or Python not from Debian) counts as present.
have_tool_for() {
  case "$1" in
    python3) command -v python3 >/dev/null ;;
    python3-venv) python3 -c 'import venv, ensurepip' 2>/dev/null ;;
    default-jdk-headless) command -v javac >/dev/null && command -v jar >/dev/null ;;
    # lcm-spy needs Java's X11 toolkit, which a headless JDK leaves out.
    default-jre) command -v java >/dev/null &&
      find "$(dirname "$(readlink -f "$(command -v java)")")/.." -name libawt_xawt.so 2>/dev/null | grep -q . ;;
    *) return 1 ;;
  esac
}

missing=()
for p in "${apt_packages[@]}"; do
  have_pkg "$p" || have_tool_for "$p" || missing+=("$p")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  line="apt-get install -y --no-install-recommends ${missing[*]}"
  if [[ $(id -u) -ne 0 ]]; then
    echo "setup.sh: missing Debian packages and not root. Run as root:" >&2
    echo "  apt-get update && $line" >&2
    exit 1
  fi
  log "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# ---- 2. Python virtual environment ------------------------------------------
venv="$root_dir/.venv"
stamp="$venv/.requirements.sha256"
want=$(sha256sum "$root_dir/requirements.txt" | cut -d' ' -f1)
if [[ ! -x "$venv/bin/python" ]]; then
  log "creating $venv"
  python3 -m venv "$venv"
fi
if [[ ! -f "$stamp" || $(cat "$stamp") != "$want" ]]; then
  log "installing Python requirements (pinned)"
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$root_dir/requirements.txt"
  echo "$want" > "$stamp"
fi

# ---- 3. CMake configure ---------------------------------------------------------
site=$("$venv/bin/python" -c 'import lcm, os; print(os.path.dirname(os.path.dirname(lcm.__file__)))')
lcm_dir="$site/lib/lcm/cmake"
[[ -f "$lcm_dir/lcmConfig.cmake" ]] || { echo "setup.sh: LCM CMake package not found in $lcm_dir" >&2; exit 1; }

build_dir=$(cd "$root_dir" && python3 - "$preset" <<'EOF'
import json, sys
presets = json.load(open("CMakePresets.json"))["configurePresets"]
p = {x["name"]: x for x in presets}[sys.argv[1]]
print(p["binaryDir"].replace("${sourceDir}/", ""))
EOF
)
if [[ ! -f "$root_dir/$build_dir/CMakeCache.txt" ]] ||
   ! grep -q "^lcm_DIR:[A-Z]*=$lcm_dir\$" "$root_dir/$build_dir/CMakeCache.txt"; then
  log "configuring CMake preset '$preset' in $build_dir"
  (cd "$root_dir" && cmake --preset "$preset" -Dlcm_DIR="$lcm_dir" \
     -DPython3_EXECUTABLE="$venv/bin/python" >/dev/null)
fi
echo "$root_dir/$build_dir"
