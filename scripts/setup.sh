# make setup: Debian ROS packages, the venv, the tools venv, the catkin workspace and its build.
# Idempotent: every step checks first and does nothing when its inputs are unchanged.
set -uo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$REPO/.venv"
YOLO_VENV="$REPO/.venv-yolo"  # the tools venv of scripts/export_yolo (requirements-yolo.txt)
WS="${SP_WS:-$REPO/.ws}"  # SP_WS: another workspace folder (parallel builds)
STAMPS="$WS/.stamps"

# Debian packages: ROS 1 (Noetic era), liboctomap, build and test tools, rviz under Xvfb.
APT_PACKAGES=(
  ros-core-dev python3-rospy python3-rostest python3-rosbag python3-tf2-ros
  python3-message-filters python3-dynamic-reconfigure libtf2-ros-dev libtf2-sensor-msgs-dev
  python3-geometry-msgs python3-nav-msgs python3-sensor-msgs python3-visualization-msgs
  python3-diagnostic-msgs python3-std-srvs python3-rosgraph-msgs python3-yaml
  libnav-msgs-dev libsensor-msgs-dev libvisualization-msgs-dev rviz python3-rviz xvfb libgl1-mesa-dri
  rosbash liboctomap-dev catkin catkin-lint libgtest-dev python3-venv python3-dev build-essential cmake
)

say() { printf '\033[1m[setup]\033[0m %s\n' "$*"; }
die() { printf '\033[1;31m[setup] error:\033[0m %s\n' "$*" >&2; exit 1; }

sha() { sha256sum | cut -d' ' -f1; }

install_debian_packages() {
  local missing=()
  for pkg in "${APT_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    say "Debian packages: all ${#APT_PACKAGES[@]} present"
    return
  fi
  say "Debian packages: installing ${missing[*]}"
  [ "$(id -u)" -eq 0 ] || die "installing Debian packages needs root (missing: ${missing[*]}); run make setup as root"
  local log; log="$(mktemp)"
  if ! DEBIAN_FRONTEND=noninteractive apt-get update -q >"$log" 2>&1; then
    grep -qi "lock" "$log" && die "apt lock is held by another process (see: $(grep -i lock "$log" | head -1))"
    die "apt-get update failed, the Debian package registry is not reachable? Last lines: $(tail -3 "$log")"
  fi
  if ! DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}" >"$log" 2>&1; then
    grep -qi "could not get lock\|lock-frontend" "$log" && die "apt lock is held by another process; retry when it is released"
    die "apt-get install of ${missing[*]} failed: $(tail -3 "$log")"
  fi
  rm -f "$log"
}

# ensure_venv NAME VENV REQUIREMENTS WHAT CONTENTS [venv options]: the venv VENV with the
# requirements file installed; pip runs only when the file changed since the last install.
ensure_venv() {
  local name="$1" venv="$2" requirements="$3" what="$4" contents="$5"; shift 5
  local file; file="$(basename "$requirements")"
  if [ ! -x "$venv/bin/python" ]; then
    say "$name: creating $venv from /usr/bin/python3 ($what)"
    /usr/bin/python3 -m venv "$@" "$venv" || die "could not create the $name $venv (is python3-venv installed?)"
  fi
  local want; want="$(sha < "$requirements")"
  if [ "$(cat "$venv/.requirements.sha256" 2>/dev/null)" = "$want" ]; then
    say "$name: $file unchanged"
    return
  fi
  say "$name: installing $file ($contents)"
  local log; log="$(mktemp)"
  if ! "$venv/bin/pip" install --disable-pip-version-check -q -r "$requirements" >"$log" 2>&1; then
    die "pip install -r $file into $venv failed (is PyPI reachable? enough disk free?): $(grep -i error "$log" | tail -3 | cut -c1-300)"
  fi
  rm -f "$log"
  echo "$want" > "$venv/.requirements.sha256"
}

create_venv() {
  ensure_venv venv "$VENV" "$REPO/requirements.txt" "with Debian's site packages for rospy" \
    "torch CPU build, numpy, scipy, opencv, pymavlink, ..." --system-site-packages
}

# The tools venv: ultralytics (and its torch and torchvision) for scripts/export_yolo only. No
# torchvision on PyPI imports beside the main venv's torch CPU build; the nodes never import it.
create_yolo_venv() {
  ensure_venv "tools venv" "$YOLO_VENV" "$REPO/requirements-yolo.txt" "ultralytics for scripts/export_yolo" \
    "torch, torchvision, ultralytics, onnx: about 6 GB"
}

# True when a real package named $1 (MAVROS's mavros_msgs, ...) is visible outside this workspace.
have_real_package() {
  local strip="$WS"
  local rpp cpp
  rpp="$(tr ':' '\n' <<<"${ROS_PACKAGE_PATH:-}" | grep -v "^$strip" | paste -sd: -)"
  cpp="$(tr ':' '\n' <<<"${CMAKE_PREFIX_PATH:-}" | grep -v "^$strip" | paste -sd: -)"
  ROS_PACKAGE_PATH="$rpp" CMAKE_PREFIX_PATH="$cpp" rospack find "$1" >/dev/null 2>&1
}

link_packages() {
  mkdir -p "$WS/src" "$STAMPS"
  # The package folder holds a link per top-level entry of the repository rather than one link
  # to the repository itself: the workspace lives inside the repository, and a link to it would
  # make a loop that rosrun's `find -L` (and roslaunch's search) walk into.
  local pkg="$WS/src/safety_pipeline"
  [ -L "$pkg" ] && rm -f "$pkg"
  mkdir -p "$pkg"
  find "$pkg" -maxdepth 1 -type l ! -exec test -e {} \; -delete
  for entry in "$REPO"/*; do
    ln -sfn "$entry" "$pkg/$(basename "$entry")"
  done
  # Each compat/ package is a wire-compatible subset, built only where the real one is missing.
  local compat name
  for compat in "$REPO"/compat/*/; do
    name="$(basename "$compat")"
    if have_real_package "$name"; then
      say "workspace: real $name found ($(rospack find "$name")); not building the compat subset"
      rm -f "$WS/src/$name"
    else
      ln -sfn "${compat%/}" "$WS/src/$name"
    fi
  done
}

# Everything whose change needs catkin_make: build files, interfaces, C++ and the script list.
build_inputs_hash() {
  (cd "$REPO" && {
    echo "venv=$VENV/bin/python"
    ls -l "$WS/src" "$WS/src/safety_pipeline"
    find package.xml CMakeLists.txt setup.py msg srv compat include src/temporal_octomap test/gtest \
         -type f 2>/dev/null | sort | xargs -r sha256sum
    ls scripts test/rostest 2>/dev/null
  } | sha)
}

build_workspace() {
  local want; want="$(build_inputs_hash)"
  if [ -f "$WS/devel/setup.bash" ] && [ "$(cat "$STAMPS/build" 2>/dev/null)" = "$want" ]; then
    say "workspace: build up to date"
    return
  fi
  say "workspace: catkin_make in $WS"
  local log="$WS/build.log"
  # The pyenv python on PATH has no catkin_pkg: build with the venv's interpreter first on PATH.
  if ! (cd "$WS" && PATH="$VENV/bin:/usr/bin:/bin" catkin_make -DPYTHON_EXECUTABLE="$VENV/bin/python" \
          -DCMAKE_BUILD_TYPE=Release >"$log" 2>&1); then
    grep -E "error|Error" "$log" | head -20 >&2
    die "catkin_make failed; full log: $log"
  fi
  echo "$want" > "$STAMPS/build"
}

install_debian_packages
create_venv
create_yolo_venv
link_packages
build_workspace
say "done: source scripts/env.sh to use the package"
