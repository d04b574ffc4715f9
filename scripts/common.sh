# Shared by scripts/run and scripts/test: install what is missing, then build.
# Sourced, not run.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${PACSTUDIO_BUILD_DIR:-$ROOT/build}"

# Debian 12 packages the build, the tests and the headless mode need.
PACKAGES=(
  cmake g++ make pkg-config
  libbullet-dev libbullet-extras-dev libeigen3-dev liburdfdom-dev libassimp-dev
  libopencv-dev libepoxy-dev libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
  libglfw3-dev libimgui-dev libstb-dev libfreetype-dev
  libcli11-dev nlohmann-json3-dev libgtest-dev libhdf5-dev python3-h5py python3-torch libspnav-dev libx11-dev libtorch-dev
  libopenmpi-dev openmpi-bin fonts-dejavu-core
  xvfb xauth
)

# Installs the packages that are not installed yet; silent when none is missing.
ensure_packages() {
  local missing=()
  local p
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "pacstudio: installing ${#missing[@]} Debian package(s): ${missing[*]}"
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "pacstudio: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
    sudo=(sudo)
  fi
  local log
  log="$(mktemp)"
  if ! { "${sudo[@]}" apt-get update -qq && \
         "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"; } \
       >"$log" 2>&1; then
    cat "$log" >&2
    echo "pacstudio: package installation failed (log above)" >&2
    exit 1
  fi
  rm -f "$log"
}

# Configures (once) and builds with all cores: everything, or what the
# arguments name (--target T...), holding BUILD_DIR.lock meanwhile.
# CMAKE_ARGS (an array, optional) adds configuration options: scripts/test
# --sanitize's.
build() {
  # One build of a folder at a time: two scripts/fuzz runs side by side (one
  # per core) each bring their target up to date first.
  local lock
  exec {lock}>"$BUILD_DIR.lock"
  flock "$lock"
  if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
    echo "pacstudio: configuring $BUILD_DIR"
    local log="$BUILD_DIR.configure.log"
    local extra=()
    [ -n "${CMAKE_ARGS+x}" ] && extra=("${CMAKE_ARGS[@]}")
    if ! cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo "${extra[@]}" >"$log" 2>&1; then
      cat "$log" >&2
      echo "pacstudio: cmake configuration failed (log above)" >&2
      exit 1
    fi
  fi
  cmake --build "$BUILD_DIR" -j"$(nproc)" "$@"
  exec {lock}>&-
}

# The sanitizer build (scripts/test --sanitize, scripts/fuzz share it):
# Debian's clang, AddressSanitizer, LeakSanitizer, UndefinedBehaviorSanitizer
# and libFuzzer's coverage, -O1 with line tables (the reports name file and
# line; full debug info cost a tenth more compile time) and assertions on,
# in build-sanitize/.
# Sets BUILD_DIR and adds clang to the packages.
use_sanitizer_build() {
  BUILD_DIR="${PACSTUDIO_SANITIZE_BUILD_DIR:-$ROOT/build-sanitize}"
  PACKAGES+=(clang libclang-rt-14-dev)
  CMAKE_ARGS=(-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only"
              -DPACSTUDIO_SANITIZE=address,undefined -DPACSTUDIO_FUZZ=ON)
}
