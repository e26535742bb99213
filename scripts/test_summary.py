#!/usr/bin/env python3
"""Summarise the JUnit XML files catkin writes (gtest, rostest, pytest).

Prints one line per failing test case and a final line
    N passed, N failed, N skipped
and exits non-zero when anything failed, errored, or no test ran at all.

usage: test_summary.py RESULTS_DIR
"""
import sys
import os
import xml.etree.ElementTree as ET


def cases(path):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        yield (os.path.basename(path), "unreadable result file", "failed", str(e))
        return
    suites = [root] if root.tag == "testsuite" else root.iter("testsuite")
    for suite in suites:
        for tc in suite.iter("testcase"):
            name = "%s.%s" % (tc.get("classname", suite.get("name", "?")), tc.get("name", "?"))
            status = "passed"
            detail = ""
            for child in tc:
                if child.tag in ("failure", "error"):
                    status = "failed"
                    detail = (child.get("message") or child.text or "").strip().splitlines()[:3]
                    detail = " | ".join(detail)
                    break
                if child.tag == "skipped":
                    status = "skipped"
            if tc.get("status") == "notrun":
                status = "skipped"
            yield (os.path.relpath(path), name, status, detail)


def main():
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(sys.argv) == 2 else 2
    top = sys.argv[1]
    counts = {"passed": 0, "failed": 0, "skipped": 0}
    for d, _, files in os.walk(top):
        for f in sorted(files):
            if not f.endswith(".xml"):
                continue
            for path, name, status, detail in cases(os.path.join(d, f)):
                counts[status] += 1
                if status == "failed":
                    print("FAILED %s (%s) %s" % (name, path, detail))
    line = "%d passed, %d failed" % (counts["passed"], counts["failed"])
    if counts["skipped"]:
        line += ", %d skipped" % counts["skipped"]
    print(line)
    if counts["failed"] or counts["passed"] == 0:
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
