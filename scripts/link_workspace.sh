#!/usr/bin/env bash
# Lays out the catkin workspace's package folder WS/src/radar_slam as a real
# folder of relative symlinks, one per top-level entry of the repository
# (CMakeLists.txt, package.xml, src, include, launch, config, ...).
#
# The workspace lives inside the checkout (.ws/ by default). A single link
# WS/src/radar_slam -> the repository would make the tree contain itself, and
# `find -L` (which rosrun and rospack use) would report "File system loop
# detected". Links to the entries cannot reach .ws/ again, and being relative
# they survive moving the checkout. Hidden entries (.git, .ws, .venv) and the
# generated out/ and build/ are not linked. Run on every build: it adds links
# for new entries and removes stale ones.
#   usage: scripts/link_workspace.sh WORKSPACE
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)"
ws="${1:?usage: link_workspace.sh WORKSPACE}"
mkdir -p "$ws/src"
pkg="$ws/src/radar_slam"
# An older layout linked the whole repository here.
[ -L "$pkg" ] && rm -f "$pkg"
mkdir -p "$pkg"
pkg_real="$(cd "$pkg" && pwd -P)"
for entry in "$repo"/*; do
  name="$(basename "$entry")"
  case "$name" in out|build) continue ;; esac
  target="$(realpath --relative-to="$pkg_real" "$entry")"
  if [ "$(readlink "$pkg/$name" 2>/dev/null)" != "$target" ]; then
    rm -rf "${pkg:?}/$name"
    ln -s "$target" "$pkg/$name"
  fi
done
# Entries that left the repository.
for link in "$pkg"/*; do
  [ -L "$link" ] || continue
  [ -e "$link" ] || rm -f "$link"
done
# A checkout that moved: the build folder still names the old paths.
cache="$ws/build/CMakeCache.txt"
if [ -f "$cache" ]; then
  home="$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$cache")"
  if [ -n "$home" ] && [ "$home" != "$(cd "$ws/src" && pwd)" ] && [ "$home" != "$(cd "$ws/src" && pwd -P)" ]; then
    echo "link_workspace: the workspace was built at $home; rebuilding in $ws"
    rm -rf "${ws:?}/build" "${ws:?}/devel" "${ws:?}/install"
  fi
fi
