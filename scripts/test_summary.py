#!/usr/bin/env python3
"""Counts the test cases in a folder of JUnit XML results (gtest, rostest, rosunit).

Prints every failed and every skipped case, then a closing line
"N passed, M failed, K skipped"; exits 1 when a case failed or errored, or when no result
was found at all (a test that never ran is not a pass).

Three rules keep the count honest:
- rostest's own wrapper files (`rostest-*.xml`) hold one case per test node, which passes
  whenever the node wrote a result file: the node's cases are counted from that file, so
  the wrapper adds only its failures (a node that crashed, timed out or wrote nothing).
- gtest marks a skipped case (`GTEST_SKIP()`) with a `<skipped>` element.
- rosunit writes a skipped Python case (`skipTest`) as a success. A Python test that
  skips prints `SKIPPED <method>: <reason>` on its standard output first (captured into
  the result's system-out), and that case is counted as skipped.
"""
import os
import re
import sys
import xml.etree.ElementTree as ET

SKIP_MARK = re.compile(r"^SKIPPED (\S+): (.*)$", re.M)


def suite_output(root):
    """The captured standard output and error of every suite in a result file."""
    text = []
    for tag in ("system-out", "system-err"):
        for node in root.iter(tag):
            text.append(node.text or "")
    return "\n".join(text)


def cases(path):
    """Yields (name, message, verdict) for every case of one result file."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as err:
        yield (os.path.basename(path), "unreadable result file: %s" % err, "failed")
        return
    wrapper = os.path.basename(path).startswith("rostest-")
    marked = {m.group(1): m.group(2).strip() for m in SKIP_MARK.finditer(suite_output(root))}
    for case in root.iter("testcase"):
        method = case.get("name", "")
        name = "%s.%s" % (case.get("classname", ""), method)
        bad = case.find("failure")
        if bad is None:
            bad = case.find("error")
        if bad is not None:
            yield (name, (bad.get("message") or bad.text or "").strip()[:300], "failed")
        elif wrapper:
            continue
        elif case.find("skipped") is not None or case.get("result") == "skipped" \
                or case.get("status") == "notrun":
            skipped = case.find("skipped")
            why = (skipped.get("message") or skipped.text or "") if skipped is not None else ""
            yield (name, why.strip()[:300], "skipped")
        elif method in marked:
            yield (name, marked[method][:300], "skipped")
        else:
            yield (name, "", "passed")


def count(folder):
    """Returns the verdict counts and the (verdict, name, file, message) lines to print."""
    counts = {"passed": 0, "failed": 0, "skipped": 0}
    lines = []
    for dirpath, _, files in sorted(os.walk(folder)):
        for f in sorted(files):
            if not f.endswith(".xml"):
                continue
            for name, message, verdict in cases(os.path.join(dirpath, f)):
                counts[verdict] += 1
                if verdict != "passed":
                    lines.append((verdict, name, f, message))
    return counts, lines


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else "build/ws/test_results"
    counts, lines = count(folder)
    for verdict in ("skipped", "failed"):
        for v, name, f, message in lines:
            if v == verdict:
                print("%s %s (%s): %s" % (verdict.upper(), name, f, message))
    if counts["passed"] + counts["failed"] == 0:
        print("no test results found in %s" % folder)
        counts["failed"] = 1
    print("%d passed, %d failed, %d skipped" % (counts["passed"], counts["failed"], counts["skipped"]))
    return 1 if counts["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
