#!/usr/bin/env bash
# Idempotent set-up for radar_slam on Debian bookworm (run as root, or with sudo).
# Installs the Debian packages the build, the tools and the tests need, and a
# Python virtual environment (.venv) with the test-only oracles from PyPI
# (cantools, python-can, evo, pytest). Anything already present is skipped.
#
#   scripts/setup.sh            everything
#   scripts/setup.sh --no-venv  Debian packages only
set -euo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

want_venv=1
for a in "$@"; do
  case "$a" in
    --no-venv) want_venv=0 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown option '$a'" >&2; exit 2 ;;
  esac
done

packages=(
  # ROS 1 from Debian (not from the ROS project's repositories)
  ros-base-dev catkin rosbash python3-rostest python3-roslaunch python3-rosbag
  libnodeletlib-tools python3-dynamic-reconfigure
  libtf2-ros-dev libtf2-geometry-msgs-dev libtf2-eigen-dev libtf2-sensor-msgs-dev
  python3-tf2-ros tf2-tools liblaser-geometry-dev
  libdiagnostic-updater-dev python3-diagnostic-updater
  python3-sensor-msgs python3-nav-msgs python3-geometry-msgs python3-tf2-msgs
  python3-std-msgs python3-diagnostic-msgs
  rviz
  # MRPT 2.5.8; mrpt-apps: the stock graphslam-engine and carmen2rawlog that
  # scripts/run_radish_stock.sh compares our SLAM against
  libmrpt-graphslam-dev libmrpt-ros1bridge-dev mrpt-apps
  # Ceres with SuiteSparse (CHOLMOD): the whole-graph optimiser full_optimizer=ceres
  libceres-dev libsuitesparse-dev
  # PCL and its ROS conversions (the registered radar point types)
  libpcl-dev libpcl-conversions-dev
  # C++ libraries and test tools
  libeigen3-dev libyaml-cpp-dev zlib1g-dev libgtest-dev libgmock-dev libbenchmark-dev
  # JSON strings in summary.json and the tools' reports
  nlohmann-json3-dev
  # make fuzz (libFuzzer) and make sanitize
  clang libclang-rt-14-dev
  # CAN tools (log2asc, canplayer: an independent reader of our candump files)
  can-utils
  # Python tools, plots, the virtual display for rviz screenshots
  python3-numpy python3-scipy python3-matplotlib python3-yaml python3-venv
  # radar_slam_batch / radar_slam_study: Dask distributed, Optuna (SQLite storage
  # through SQLAlchemy), scikit-learn for Optuna's fANOVA parameter importances
  python3-distributed python3-optuna python3-sklearn
  xvfb imagemagick
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#packages[@]} Debian packages present"
fi

if [ "$want_venv" -eq 1 ]; then
  venv="$here/.venv"
  stamp="$venv/.radar_slam-requirements"
  req="$here/scripts/requirements-test.txt"
  if [ -f "$stamp" ] && cmp -s "$stamp" "$req" && "$venv/bin/python" -c 'import cantools, can, evo, pytest' 2>/dev/null; then
    echo "setup: test virtual environment up to date ($venv)"
  else
    echo "setup: creating the test virtual environment in $venv"
    /usr/bin/python3 -m venv --system-site-packages "$venv"
    "$venv/bin/pip" install -q --disable-pip-version-check -r "$req"
    cp "$req" "$stamp"
  fi
fi
echo "setup: done"
