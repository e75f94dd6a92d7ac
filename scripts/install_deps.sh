#!/usr/bin/env bash
# Installs the Debian 12 packages the toolkit builds against, only those missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build
  libeigen3-dev libceres-dev libsuitesparse-dev
  libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  liburdfdom-dev libyaml-cpp-dev nlohmann-json3-dev
  libassimp-dev  # collision meshes in every format description packages use (STL, OBJ, DAE)
  libqhull-dev   # their convex hulls, which the capsules are fitted to
  libmujoco-dev  # MJCF models read through MuJoCo's compiler; its dynamics check ours
  libsqlite3-dev # ROS 2 bags in rosbag2's SQLite storage (.db3)
  libzstd-dev liblz4-dev  # the compressed chunks of ROS 2 bags in MCAP
  python3-dev pybind11-dev python3-numpy python3-pytest
  chromium  # the excitation preview test renders its page headless
  libpng-dev  # which reads back the screenshots it takes of the 3D scene
  nodejs  # npm below: three.js and esbuild, bundled into the preview page
)
# Debian's npm, unless one came with another Node.js (nodesource's does).
command -v npm >/dev/null || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" \
    || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all packages present" >&2
else
  echo "install_deps: installing ${missing[*]}" >&2
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# three.js and esbuild at the versions package-lock.json pins, into
# reports/web/node_modules (again only when the lock changed). No install
# scripts: esbuild finds its platform binary without its own.
web="$(cd "$(dirname "$0")/.." && pwd)/reports/web"
if [ ! -f "$web/node_modules/.package-lock.json" ] ||
   [ "$web/package-lock.json" -nt "$web/node_modules/.package-lock.json" ]; then
  echo "install_deps: npm ci in reports/web (three.js, esbuild)" >&2
  npm ci --prefix "$web" --no-audit --no-fund --ignore-scripts --loglevel=error
fi
