#!/usr/bin/env python3
"""Fails when a ctest JUnit report (ctest --output-junit) lists a skipped test.

On the CI machine everything a test needs is installed (tools/install-deps.sh),
so a skip there means a check silently did not run.
Usage: tools/check-no-skips.py build/ctest-junit.xml [more.xml ...]
"""
import sys
import xml.etree.ElementTree as ET


def skipped_tests(path):
    root = ET.parse(path).getroot()
    cases = list(root.iter("testcase"))
    if not cases:
        raise SystemExit(f"{path}: no test cases (did ctest run?)")
    out = []
    for case in cases:
        skip = case.find("skipped")
        if skip is not None or case.get("status") in ("notrun", "skipped", "disabled"):
            text = case.findtext("system-out") or ""
            lines = [l.strip() for l in text.splitlines()]
            at = [i for i, l in enumerate(lines) if l.endswith("Skipped")]
            said = " ".join(lines[at[0]:at[0] + 2]) if at else ""
            reason = said if said else (skip.get("message") if skip is not None else case.get("status"))
            out.append(f"{case.get('name')}: {reason}")
    return len(cases), out


def main(paths):
    if not paths:
        raise SystemExit(__doc__)
    failed = False
    for path in paths:
        total, skipped = skipped_tests(path)
        if skipped:
            failed = True
            print(f"{path}: {len(skipped)} of {total} tests skipped:")
            for line in skipped:
                print(f"  {line}")
        else:
            print(f"{path}: all {total} tests ran")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
