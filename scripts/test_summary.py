#!/usr/bin/env python3
"""Counts the test cases in a folder of JUnit XML results (gtest, rostest, rosunit).

Prints every failed case and a closing line "N passed, M failed"; exits 1 when a case
failed or errored, or when no result was found at all (a test that never ran is not a
pass).
"""
import os
import sys
import xml.etree.ElementTree as ET


def cases(path):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as err:
        yield (os.path.basename(path), "unreadable result file: %s" % err, "failed")
        return
    for case in root.iter("testcase"):
        name = "%s.%s" % (case.get("classname", ""), case.get("name", ""))
        bad = case.find("failure")
        if bad is None:
            bad = case.find("error")
        if bad is not None:
            yield (name, (bad.get("message") or bad.text or "").strip()[:300], "failed")
        elif case.find("skipped") is not None or case.get("status") == "notrun":
            yield (name, "", "skipped")
        else:
            yield (name, "", "passed")


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else "build/ws/test_results"
    counts = {"passed": 0, "failed": 0, "skipped": 0}
    for dirpath, _, files in os.walk(folder):
        for f in sorted(files):
            if not f.endswith(".xml"):
                continue
            for name, message, verdict in cases(os.path.join(dirpath, f)):
                counts[verdict] += 1
                if verdict == "failed":
                    print("FAILED %s (%s): %s" % (name, f, message))
    if counts["skipped"]:
        print("%d skipped (see messages above)" % counts["skipped"])
    if counts["passed"] + counts["failed"] == 0:
        print("no test results found in %s" % folder)
        counts["failed"] = 1
    print("%d passed, %d failed" % (counts["passed"], counts["failed"]))
    return 1 if counts["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
