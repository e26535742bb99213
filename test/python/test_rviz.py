"""rviz loads config/radar_slam.rviz under a virtual display and renders the
replay of the bundled lap (replay.launch rviz:=true): it stays up, logs no
error of ours, and its 3D view shows the scan, points, map and trajectories.

The one message tolerated is rviz's Map shader link warning on Mesa's software
renderer ("active samplers with a different type refer to the same texture
image unit"), a known upstream rviz/OGRE issue (ros2/rviz#463) that does not
affect what is drawn.
"""
import os
import shutil
import signal
import subprocess
import time

import numpy as np
import pytest

KNOWN_UPSTREAM = ("active samplers with a different type refer to the same texture image unit",
                  "rviz/glsl120/indexed_8bit_image")


def _free_display():
    for n in range(90, 120):
        if not os.path.exists("/tmp/.X11-unix/X%d" % n) and not os.path.exists("/tmp/.X%d-lock" % n):
            return n
    pytest.fail("no free X display number")


@pytest.mark.skipif(shutil.which("Xvfb") is None or shutil.which("import") is None, reason="Xvfb/imagemagick missing")
def test_rviz_renders_the_replay(tmp_path):
    n = _free_display()
    xvfb = subprocess.Popen(["Xvfb", ":%d" % n, "-screen", "0", "1500x900x24"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    env = dict(os.environ, DISPLAY=":%d" % n, ROS_MASTER_URI="http://127.0.0.1:%d" % (11400 + n))
    log = open(tmp_path / "launch.log", "w")
    launch = None
    try:
        time.sleep(1.0)
        launch = subprocess.Popen(["roslaunch", "-p", str(11400 + n), "radar_slam", "replay.launch", "rviz:=true"],
                                  env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        time.sleep(30.0)  # 2 s delay + 1 s DDAF buffer + the first map and loop
        assert launch.poll() is None, "replay.launch ended early: " + (tmp_path / "launch.log").read_text()[-2000:]
        shot = tmp_path / "rviz.png"
        subprocess.run(["import", "-display", ":%d" % n, "-window", "root", str(shot)], check=True)
        out = os.environ.get("RADAR_SLAM_RVIZ_SCREENSHOT")
        if out:
            shutil.copy(shot, out)
    finally:
        if launch is not None and launch.poll() is None:
            os.killpg(launch.pid, signal.SIGINT)
            try:
                launch.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(launch.pid, signal.SIGKILL)
        xvfb.terminate()
        xvfb.wait(timeout=10)
        log.close()
    text = (tmp_path / "launch.log").read_text()
    assert "process has died" not in text.split("shutting down")[0], text[-3000:]
    errors = [l for l in text.splitlines() if "[ERROR]" in l and not any(k in l for k in KNOWN_UPSTREAM)]
    # The upstream shader message spans several lines; only its first carries [ERROR].
    assert not errors, "\n".join(errors[:10])
    # The 3D view (right of the displays panel) is drawn on, not blank.
    import matplotlib.image
    img = (matplotlib.image.imread(str(shot))[:, :, :3] * 255).astype(int)
    view = img[80:850, 380:1480]
    background = np.array([40, 40, 44])
    drawn = np.abs(view - background).sum(axis=2) > 60
    assert drawn.mean() > 0.05, "the 3D view is nearly empty (%.3f of its pixels drawn)" % drawn.mean()
    ddaf_green = (np.abs(view - np.array([0, 255, 127])).sum(axis=2) < 60).sum()
    assert ddaf_green > 200, "no DDAF points drawn (%d pixels)" % ddaf_green
