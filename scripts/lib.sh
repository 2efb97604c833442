# Shared by scripts/demo and scripts/test: install what is missing, configure, build.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

DEBIAN_PACKAGES=(cmake ninja-build pkg-config g++ libembree-dev libosd-dev libopenexr-dev libimath-dev
  libopencolorio-dev opencolorio-tools libopenimageio-dev openimageio-tools libtbb-dev libfmt-dev
  nlohmann-json3-dev libcli11-dev libtinyobjloader-dev libgtest-dev googletest libbenchmark-dev
  python3 python3-jsonschema fonts-dejavu-core)
# For the farm test's local Slurm cluster (tests/farm): installed when possible; without
# them that test skips and says why.
OPTIONAL_PACKAGES=(slurmctld slurmd slurm-client munge)

missing_packages() {
  local p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}

# Install the Debian packages that are not installed yet (nothing when all are present),
# then the optional ones (a failure there is reported, not fatal).
ensure_packages() {
  local missing optional SUDO=""
  missing=($(missing_packages "${DEBIAN_PACKAGES[@]}"))
  optional=($(missing_packages "${OPTIONAL_PACKAGES[@]}"))
  if [ ${#missing[@]} -eq 0 ] && [ ${#optional[@]} -eq 0 ]; then return 0; fi
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq || true
  if [ ${#missing[@]} -gt 0 ]; then
    echo "== installing ${#missing[@]} Debian packages: ${missing[*]}"
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
  if [ ${#optional[@]} -gt 0 ]; then
    echo "== installing ${#optional[@]} optional Debian packages: ${optional[*]}"
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${optional[@]}" ||
      echo "== could not install ${optional[*]}: the Slurm farm test will skip"
  fi
}

# configure_and_build BUILD_DIR [cmake args...]: incremental after the first time.
configure_and_build() {
  local dir="$1"; shift
  if [ ! -f "$ROOT/$dir/build.ninja" ]; then
    echo "== configuring $dir"
    cmake -S "$ROOT" -B "$ROOT/$dir" -G Ninja "$@" > "$ROOT/$dir.configure.log" 2>&1 || {
      cat "$ROOT/$dir.configure.log"; return 1; }
  fi
  echo "== building $dir"
  local t0=$SECONDS
  cmake --build "$ROOT/$dir" -j"$(nproc)"
  echo "== built $dir in $((SECONDS - t0)) s"
}
