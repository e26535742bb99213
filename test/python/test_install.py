"""The install space works on its own: after `catkin_make install` (which
scripts/run_tests.sh runs before the tests), a shell that sources only
install/setup.bash finds the package, its tools, its config and its bundled
recording there, and `roslaunch` of the aggregator and EKF as nodelets from the
install space publishes radar/points and odometry. No installed file names the
source tree's config or bags folder (no source path baked in at build time).

RADAR_SLAM_INSTALL is the workspace's install prefix (set by CMake)."""
import os
import socket
import subprocess
import time

import pytest


@pytest.fixture(scope="module")
def install_dir():
    d = os.environ.get("RADAR_SLAM_INSTALL")
    if not d or not os.path.isfile(os.path.join(d, "setup.bash")):
        pytest.fail("RADAR_SLAM_INSTALL must point at an install space with setup.bash "
                    "(scripts/run_tests.sh runs catkin_make install first)")
    return d


def _only_install(install_dir):
    """The install space's setup chains the workspace it was built in (its src
    among ROS_PACKAGE_PATH): keep only what is not that workspace, so that the
    package is found in the install space alone."""
    ws = os.path.dirname(os.path.realpath(install_dir))
    return (f"export ROS_PACKAGE_PATH=$(echo \"$ROS_PACKAGE_PATH\" | tr ':' '\\n' | "
            f"grep -v '^{ws}/\\(src\\|devel\\)' | paste -sd: -)")


def _sh(install_dir, cmd, timeout=120, check=True, extra_env=None):
    """Runs cmd in bash with a clean environment that sources only the install space."""
    env = {"HOME": os.environ.get("HOME", "/root"), "PATH": "/usr/bin:/bin:/usr/sbin:/sbin",
           "LANG": "C.UTF-8"}
    env.update(extra_env or {})
    r = subprocess.run(["bash", "-c", f"source '{install_dir}/setup.bash' && {_only_install(install_dir)} && {cmd}"], env=env,
                       capture_output=True, text=True, timeout=timeout)
    if check and r.returncode != 0:
        pytest.fail(f"{cmd!r} exited {r.returncode}:\n{r.stdout}\n{r.stderr}")
    return r


def test_package_found_in_install_space(install_dir):
    r = _sh(install_dir, "rospack find radar_slam")
    assert os.path.realpath(r.stdout.strip()) == os.path.realpath(os.path.join(install_dir, "share", "radar_slam"))
    share = os.path.join(install_dir, "share", "radar_slam")
    for f in ("package.xml", "nodelets.xml", "config/tuktuk.yaml", "config/graphslam.ini", "config/ars408.dbc",
              "launch/replay.launch", "launch/tuktuk.launch", "bags/garage_cars1_reflectors_low.bag"):
        assert os.path.isfile(os.path.join(share, f)), f
    assert not os.path.exists(os.path.join(share, "bags", "generated"))


def test_every_nodelet_library_and_launched_node_is_installed(install_dir):
    # nodelets.xml's libraries and every radar_slam node a shipped launch file
    # starts exist in the install space (a launch from it would fail otherwise).
    import glob
    import re
    share = os.path.join(install_dir, "share", "radar_slam")
    with open(os.path.join(share, "nodelets.xml")) as f:
        libs = re.findall(r'<library path="lib/([^"]+)"', f.read())
    assert libs
    for lib in libs:
        assert os.path.isfile(os.path.join(install_dir, "lib", lib + ".so")), lib
    types = set()
    for launch in glob.glob(os.path.join(share, "launch", "*.launch")):
        with open(launch) as f:
            for node in re.findall(r"<node\b[^>]*>", f.read()):
                if re.search(r'pkg="radar_slam"', node):
                    m = re.search(r'type="([^"]+)"', node)
                    if m:
                        types.add(m.group(1))
    assert "radar_landmarks" in types or "ddaf" in types
    for t in sorted(types):
        assert os.access(os.path.join(install_dir, "lib", "radar_slam", t), os.X_OK), t


def test_tools_use_installed_config(install_dir):
    # simulate_garage reads config/worlds through the package path resolver.
    r = _sh(install_dir, "rosrun radar_slam simulate_garage --list")
    assert "garage_cars1_reflectors_low" in r.stdout
    # Beside the executable, with no package path at all (PREFIX/lib/radar_slam -> PREFIX/share/radar_slam).
    exe = os.path.join(install_dir, "lib", "radar_slam", "simulate_garage")
    r = subprocess.run(["env", "-u", "ROS_PACKAGE_PATH", exe, "--list"], capture_output=True, text=True,
                       env={"PATH": "/usr/bin:/bin", "LD_LIBRARY_PATH": os.path.join(install_dir, "lib") + ":/usr/lib"})
    assert r.returncode == 0, r.stderr
    assert "garage_cars1_reflectors_low" in r.stdout
    r = _sh(install_dir, "rosrun radar_slam evaluate --help")
    assert "--gt" in r.stdout
    # Every report tool the README documents runs from the install space (its
    # scripts/lib installed beside it).
    for tool in ("relation_error", "floorplan_reach", "edge_error", "plot_trajectories", "plot_landmarks", "compare_runs",
                 "evaluate_ego_motion", "validate_bag"):
        r = _sh(install_dir, f"rosrun radar_slam {tool} --help")
        assert "usage" in r.stdout.lower(), (tool, r.stdout)


def test_no_source_path_baked_in(install_dir):
    src = os.path.realpath(os.environ.get("RADAR_SLAM_SRC", ""))
    assert src and os.path.isdir(src)
    repo = os.path.dirname(os.path.realpath(os.path.join(src, "package.xml")))  # through the workspace's links
    needles = [(d + sub).encode() for d in {src, repo} for sub in ("/config", "/bags")]
    offenders = []
    for root, _, files in os.walk(install_dir):
        for name in files:
            path = os.path.join(root, name)
            if os.path.islink(path) or not os.path.isfile(path):
                continue
            data = open(path, "rb").read()
            if any(n in data for n in needles):
                offenders.append(path)
    assert offenders == []


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_roslaunch_from_install_space(install_dir):
    port = _free_port()
    env = {"ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_IP": "127.0.0.1",
           "ROS_LOG_DIR": os.path.join(os.environ.get("TMPDIR", "/tmp"), f"radar_slam_install_{port}")}
    share = os.path.join(install_dir, "share", "radar_slam")
    log = os.path.join(share, "bags", "garage_cars1_reflectors_low.candump.gz")
    launch = subprocess.Popen(
        ["bash", "-c", f"source '{install_dir}/setup.bash' && {_only_install(install_dir)} && exec roslaunch -p {port} radar_slam aggregator.launch "
                       f"nodelet:=true loop:=true candump_file:={log}"],
        env={"HOME": os.environ.get("HOME", "/root"), "PATH": "/usr/bin:/bin", **env},
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.time() + 60
        got = {}
        for topic in ("/radar/points", "/odometry"):
            while topic not in got and time.time() < deadline:
                r = _sh(install_dir, f"timeout 10 rostopic echo -n 1 {topic}/header/frame_id", check=False,
                        extra_env=env, timeout=30)
                if r.returncode == 0 and r.stdout.strip():
                    got[topic] = r.stdout.split()[0].strip("'\"")
        assert got.get("/radar/points") == "base_link", got
        assert got.get("/odometry") == "odom", got
    finally:
        launch.terminate()
        try:
            out, _ = launch.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            launch.kill()
            out, _ = launch.communicate()
    for bad in ("has died", "cannot launch node", "Failed to load nodelet", "ResourceNotFound"):
        assert bad not in out, out[-3000:]


def test_rosrun_in_devel_space_walks_no_loop():
    # The workspace sits inside the checkout; its package folder holds links to
    # the repository's entries, never to the repository itself, so rosrun's
    # `find -L` over the package meets no loop.
    env = dict(os.environ)
    if not env.get("ROS_PACKAGE_PATH"):
        pytest.fail("run through catkin_make run_tests (devel space sourced)")
    r = subprocess.run(["rosrun", "radar_slam", "evaluate", "--help"], capture_output=True, text=True, env=env,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    assert "File system loop" not in r.stderr + r.stdout
    assert "--gt" in r.stdout
