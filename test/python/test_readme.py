"""The README's parameter tables say what the code does: for every node, the
parameters and defaults in its README table are exactly those its --help
prints from the options struct."""
import os
import re
import subprocess

import pytest

NODES = {"can_aggregator": "### can_aggregator", "odometry_ekf": "### odometry_ekf", "ddaf": "### ddaf",
         "mrpt_graphslam": "### mrpt_graphslam", "radar_ego_motion": "### radar_ego_motion",
         "radar_landmarks": "### radar_landmarks"}


def _readme_params(src_dir, heading):
    text = open(os.path.join(src_dir, "README.md")).read()
    start = text.index(heading)
    nxt = text.find("\n### ", start + 1)
    nxt2 = text.find("\n## ", start + 1)
    end = min(x for x in (nxt, nxt2, len(text)) if x > 0)
    params = {}
    in_table = False
    for line in text[start:end].splitlines():
        if line.startswith("| parameter |"):
            in_table = True
        elif not line.startswith("|"):
            in_table = False
        if not in_table:
            continue
        m = re.match(r"\|\s*`~([a-zA-Z_/]+)`\s*\|\s*([^|]*?)\s*\|", line)
        if m:
            params[m.group(1)] = m.group(2).replace("`", "").strip()
    return params


def _help_params(bin_dir, node):
    out = subprocess.run([os.path.join(bin_dir, node), "--help"], capture_output=True, text=True, check=True).stdout
    params = {}
    lines = out.splitlines()
    start = next((i for i, l in enumerate(lines) if l.startswith("parameters (")), len(lines))
    for line in lines[start + 1:]:
        m = re.match(r"\s+~([a-zA-Z_/]+)\s+(.*?)\s{2,}", line + "  ")
        if m:
            params[m.group(1)] = m.group(2).strip()
    return params


@pytest.mark.parametrize("node", sorted(NODES))
def test_readme_table_matches_help(node, bin_dir, src_dir):
    readme = _readme_params(src_dir, NODES[node])
    helped = _help_params(bin_dir, node)
    assert helped, "no parameters in %s --help" % node
    assert set(readme) == set(helped), "README has %s, --help has %s" % (
        sorted(set(readme) - set(helped)), sorted(set(helped) - set(readme)))
    for name, value in helped.items():
        assert readme[name] == value, "~%s: README says %r, the code %r" % (name, readme[name], value)


def _readme_key_table(src_dir, section, header, prefix, end_marker):
    """The `prefix.KEY` rows of the table whose header starts with `header`,
    within the README section that starts at `section` (up to the next
    `end_marker`): key -> default as written."""
    text = open(os.path.join(src_dir, "README.md")).read()
    start = text.index(section)
    end = text.index(end_marker, start + 1)
    keys = {}
    in_table = False
    for line in text[start:end].splitlines():
        if line.startswith(header):
            in_table = True
        elif not line.startswith("|"):
            in_table = False
        if not in_table:
            continue
        m = re.match(r"\|\s*`(" + re.escape(prefix) + r"\.[a-z_]+)`\s*\|\s*([^|]*?)\s*\|", line)
        if m:
            keys[m.group(1)] = m.group(2).replace("`", "").strip()
    return keys


def _readme_config_keys(src_dir):
    return _readme_key_table(src_dir, "### can_aggregator", "| config key |", "aggregation", "\n### ")


def _assert_help_keys_match_readme(bin_dir, tool, prefix, readme):
    """`tool --help`'s `prefix.KEY  default` lines against the README table
    `readme` (key -> default): the same keys, the same defaults."""
    out = subprocess.run([os.path.join(bin_dir, tool), "--help"], capture_output=True, text=True,
                         check=True).stdout
    helped = {}
    for line in out.splitlines():
        m = re.match(r"\s+(" + re.escape(prefix) + r"\.[a-z_]+)\s+(\S+)", line)
        if m:
            helped[m.group(1)] = m.group(2)
    assert helped, "no %s.* keys in %s --help" % (prefix, tool)
    assert set(readme) == set(helped), "README has %s, --help has %s" % (
        sorted(set(readme) - set(helped)), sorted(set(helped) - set(readme)))
    for name, value in helped.items():
        assert readme[name] == value, "%s: README says %r, the code %r" % (name, readme[name], value)


def test_readme_aggregation_keys_match_help(bin_dir, src_dir):
    """can_aggregator's configuration-key table (the aggregation: section)
    against the keys its --help prints from AggregatorOptions' table."""
    _assert_help_keys_match_readme(bin_dir, "can_aggregator", "aggregation", _readme_config_keys(src_dir))


def _readme_sim_keys(src_dir):
    return _readme_key_table(src_dir, "## Garage simulator", "| simulate_garage key |", "sim", "\n## ")


def test_readme_simulator_keys_match_help(bin_dir, src_dir):
    """The simulator section's key table (simulate_garage --set sim.KEY, and
    --laps, --speed, --seed, --start-time) against the keys its --help prints
    from SimulatorOptions' table."""
    _assert_help_keys_match_readme(bin_dir, "simulate_garage", "sim", _readme_sim_keys(src_dir))

def test_readme_offline_stage_keys_match_help(bin_dir, src_dir):
    """The command-line section's ghost-rejection key table (radar_slam_offline
    --set doppler.KEY / ghost.KEY) against the keys and defaults its --help
    prints from DopplerFilterOptions' and BehindSurfaceOptions' tables."""
    for prefix in ("doppler", "ghost"):
        readme = _readme_key_table(src_dir, "## Command-line tools", "| offline stage key |", prefix, "\n## ")
        _assert_help_keys_match_readme(bin_dir, "radar_slam_offline", prefix, readme)
