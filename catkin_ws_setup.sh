#!/usr/bin/env bash
# quad_grasp workspace setup: installs Debian 12's ROS 1 and the suite's dependencies, builds the
# workspace (the repository root is the catkin workspace), and optionally runs the tests or the demo.
#
#   ./catkin_ws_setup.sh              install what is missing, build
#   ./catkin_ws_setup.sh --test       ... then run every unit test and rostest; last line "N passed, N failed"
#   ./catkin_ws_setup.sh --demo [roslaunch args]   ... then run the default moving-target grasp, headless
#   options: --with-rviz (also install RViz and Xvfb for headless snapshots), --skip-apt, --debug (Debug build), -j N, -h
#
# Idempotent: apt is skipped when every package is present, and the build is incremental.
# Nothing needs to be sourced in the caller's shell; ROS logs go to ./logs (ROS_HOME).
set -eo pipefail

WS="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
MODE=build
WITH_RVIZ=0
SKIP_APT=0
BUILD_TYPE=Release
JOBS="$(nproc 2>/dev/null || echo 2)"
DEMO_ARGS=()

usage() { sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
say() { printf '\033[1m[quad_grasp]\033[0m %s\n' "$*"; }
die() { printf '[quad_grasp] ERROR: %s\n' "$*" >&2; exit 1; }

while [ $# -gt 0 ]; do
  case "$1" in
    --test) MODE=test ;;
    --demo) MODE=demo; shift; DEMO_ARGS=("$@"); break ;;
    --with-rviz) WITH_RVIZ=1 ;;
    --skip-apt) SKIP_APT=1 ;;
    --debug) BUILD_TYPE=Debug ;;
    -j) shift; JOBS="$1" ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown option '$1'" ;;
  esac
  shift
done

# ---------------------------------------------------------------- 1. Debian packages
PACKAGES=(
  # toolchain (a minimal Debian 12 has none of these)
  build-essential cmake python3 pkg-config
  # ROS 1 from Debian (no /opt/ros): catkin, roscpp, messages, tf2, rosbag, rostest, CLI tools
  catkin libroscpp-dev ros-message-generation ros-message-runtime rosout
  ros-std-msgs ros-geometry-msgs ros-nav-msgs ros-sensor-msgs ros-visualization-msgs ros-std-srvs
  libstd-msgs-dev libgeometry-msgs-dev libnav-msgs-dev libsensor-msgs-dev libvisualization-msgs-dev
  libstd-srvs-dev libros-rosgraph-msgs-dev ros-rosgraph-msgs
  libtf2-ros-dev libtf2-eigen-dev libtf2-geometry-msgs-dev tf2-tools
  librosbag-dev python3-rosbag librostest-dev python3-rostest python3-roslaunch python3-rostopic
  rosbash python3-rosnode python3-rosservice python3-rosmsg python3-rosparam
  python3-geometry-msgs python3-nav-msgs python3-sensor-msgs python3-visualization-msgs
  python3-tf2-msgs python3-std-srvs python3-std-msgs python3-rosgraph-msgs
  # nodelets: the pipeline's nodes in one process (lockstep runs; README, "Nodelets")
  libnodeletlib-dev libnodeletlib-tools
  # numerics and tests
  libroslib-dev
  libeigen3-dev libnlopt-cxx-dev libboost-dev libyaml-cpp-dev libgtest-dev libbenchmark-dev
  # the optimality benchmark's reference solver (optimality_benchmark and its test; the planner does not link it)
  coinor-libipopt-dev
  # bag inspection and plots
  python3-numpy python3-matplotlib python3-yaml
  # roslaunch's machine:= (remote launch over ssh) needs paramiko, only a Recommends of roslaunch
  python3-paramiko
)
# RViz, and what rviz_snapshot needs to render a bag headless: a virtual X server, software OpenGL,
# Pillow's X screen grab
[ "$WITH_RVIZ" = 1 ] && PACKAGES+=(rviz xvfb libgl1-mesa-dri python3-pil)

missing_packages() {
  local p
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}\n' "$p" 2>/dev/null | grep -q '^install ok installed$' || echo "$p"
  done
}

install_packages() {
  local missing
  missing="$(missing_packages | tr '\n' ' ')"
  if [ -z "${missing// /}" ]; then
    say "apt: all ${#PACKAGES[@]} Debian packages present, skipping apt"
    return
  fi
  [ "$SKIP_APT" = 1 ] && die "missing Debian packages and --skip-apt given: $missing"
  command -v apt-get >/dev/null || die "apt-get not found: this script targets Debian 12 (bookworm)"
  local SUDO=()
  if [ "$(id -u)" != 0 ]; then
    command -v sudo >/dev/null || die "not root and no sudo: install as root: apt-get install $missing"
    SUDO=(sudo)
  fi
  say "apt: installing $missing"
  export DEBIAN_FRONTEND=noninteractive
  "${SUDO[@]}" apt-get update -q || die "apt-get update failed"
  "${SUDO[@]}" apt-get install -y -q --no-install-recommends $missing || die "apt-get install failed"
}

install_packages

# ---------------------------------------------------------------- 2. environment
# Debian's catkin Python modules live under /usr/bin/python3; a pyenv/conda python3 earlier on PATH
# breaks catkin's Python steps and rostest scripts, so the system interpreter goes first.
export PATH="/usr/bin:/bin:$PATH"
export ROS_HOME="$WS/logs/ros"
export ROS_LOG_DIR="$ROS_HOME/log"
export PYTHONDONTWRITEBYTECODE=1
# Tests and the demo run on this machine only; a minimal system may not even resolve its own host name.
if [ -z "${ROS_IP:-}" ] && [ -z "${ROS_HOSTNAME:-}" ]; then export ROS_IP=127.0.0.1; fi
if [ -z "${ROS_MASTER_URI:-}" ]; then export ROS_MASTER_URI=http://127.0.0.1:11311; fi
mkdir -p "$ROS_LOG_DIR"
cd "$WS"

source_devel() {
  # devel/setup.bash is not `set -u` safe; we never use -u.
  # shellcheck disable=SC1091
  source "$WS/devel/setup.bash" || die "cannot source devel/setup.bash (did the build succeed?)"
}

# ---------------------------------------------------------------- 3. build
CMAKE_ARGS=(
  -DCMAKE_BUILD_TYPE="$BUILD_TYPE"
  -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3
  -DCATKIN_ENABLE_TESTING=ON
)
say "build: catkin_make ($BUILD_TYPE, -j$JOBS) in $WS (log: logs/build.log)"
build() { catkin_make -j"$JOBS" "${CMAKE_ARGS[@]}" "$@" > "$WS/logs/build.log" 2>&1; }
# A message that gained a field of a new type makes an existing build/ stop with "... have changed.
# Please rerun cmake." (genmsg's dependency check): rerun it once, as it asks.
built=0
if build; then
  built=1
elif grep -q 'have changed. Please rerun cmake' "$WS/logs/build.log"; then
  say "build: message dependencies changed since the last build: rerunning cmake"
  build --force-cmake && built=1
fi
if [ "$built" != 1 ]; then
  pkg="$(grep -oE 'src/(quad_[a-z_]+)' "$WS/logs/build.log" | tail -n 1 | cut -d/ -f2)"
  grep -E 'error:|Error:|CMake Error' "$WS/logs/build.log" | head -n 10 >&2 || true
  die "build failed${pkg:+ in package $pkg} (full log: logs/build.log)"
fi

# ---------------------------------------------------------------- 4. tests
run_tests() {
  source_devel
  say "test: building test targets"
  if ! make -C "$WS/build" -j"$JOBS" tests > "$WS/logs/build_tests.log" 2>&1; then
    tail -n 40 "$WS/logs/build_tests.log"
    die "building the tests failed (full log: logs/build_tests.log)"
  fi
  rm -rf "$WS/build/test_results"
  say "test: running every gtest and rostest (one at a time; log: logs/run_tests.log)"
  # catkin's run_tests exits 0 even when tests fail: the verdict comes from the result files below.
  make -C "$WS/build" -j1 -k run_tests 2>&1 | tee "$WS/logs/run_tests.log" \
    | grep --line-buffered -E '^\[  (FAILED|PASSED)  \]|Failure|FAILURE|^\[ROSTEST\]|^-- run_tests.py: verify' || true
  /usr/bin/python3 - "$WS/build/test_results" <<'PY'
# Count test cases from the JUnit XML files catkin wrote (one per gtest binary or rostest); a binary
# that crashed before writing results appears as catkin's MISSING-RESULT failure. Cases are deduplicated
# because gtest 1.12 files would otherwise be counted twice by catkin_test_results.
import os, sys, xml.etree.ElementTree as ET
root = sys.argv[1]
seen, failed, passed, skipped = set(), [], 0, 0
files = [os.path.join(d, f) for d, _, fs in os.walk(root) for f in fs if f.endswith('.xml')]
for path in sorted(files):
    try:
        tree = ET.parse(path)
    except ET.ParseError as e:
        failed.append('%s (unreadable result file: %s)' % (os.path.relpath(path, root), e))
        continue
    for case in tree.iter('testcase'):
        key = (path, case.get('classname'), case.get('name'))
        if key in seen:
            continue
        seen.add(key)
        if case.find('failure') is not None or case.find('error') is not None:
            failed.append('%s: %s.%s' % (os.path.relpath(path, root), case.get('classname'), case.get('name')))
        elif case.find('skipped') is not None or case.get('status') == 'notrun':
            skipped += 1
        else:
            passed += 1
if not files:
    failed.append('no test result files under %s' % root)
for f in failed:
    print('FAILED:', f)
print('%d passed, %d failed' % (passed, len(failed)) + (', %d skipped' % skipped if skipped else ''))
sys.exit(1 if failed or passed == 0 else 0)
PY
}

case "$MODE" in
  build)
    say "done. To use the workspace in a shell: source $WS/devel/setup.bash"
    ;;
  test)
    run_tests
    ;;
  demo)
    source_devel
    BAG="$WS/logs/grasp_demo.bag"
    for a in "${DEMO_ARGS[@]}"; do case "$a" in bag:=*) BAG="${a#bag:=}" ;; esac; done
    say "demo: roslaunch quad_bringup grasp_demo.launch bag:=$BAG ${DEMO_ARGS[*]} (headless, log: logs/demo.log)"
    roslaunch quad_bringup grasp_demo.launch bag:="$BAG" "${DEMO_ARGS[@]}" 2>&1 | tee "$WS/logs/demo.log" \
      | grep --line-buffered -E '^grasp [0-9]|^mission:|ERROR|FATAL' || true
    if ! grep -q '^mission: all grasps succeeded' "$WS/logs/demo.log"; then
      die "the demo mission did not succeed (full log: logs/demo.log)"
    fi
    say "demo: bag written to $BAG; inspecting it and plotting to logs/plots/"
    /usr/bin/python3 "$WS/quad_bringup/scripts/inspect_grasp" "$BAG" --plots "$WS/logs/plots" \
      || die "inspect_grasp could not read $BAG"
    ;;
esac
