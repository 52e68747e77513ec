#!/usr/bin/env python3
"""Rewrite the key tables of docs/configuration.md from `hilgate help config ID --markdown`.

Each section whose heading reads "### `ID`" gets the table of configuration table ID right under the
heading (replacing the one there). The parser's own list (bridge/config/config_keys.cpp) is the source;
tests/integration/config_reference_test.py fails when the page and the list differ.
usage: tools/docs/config_tables.py build/hilgate [docs/configuration.md]
"""
import re
import subprocess
import sys

HEADING = re.compile(r"^### `([^`]+)`")


def table_of(hilgate, table_id):
    out = subprocess.run([hilgate, "help", "config", table_id, "--markdown"], check=True,
                         capture_output=True, text=True).stdout
    return out.rstrip("\n").split("\n")


def main():
    hilgate = sys.argv[1]
    path = sys.argv[2] if len(sys.argv) > 2 else "docs/configuration.md"
    lines = open(path, encoding="utf-8").read().split("\n")
    out, i = [], 0
    while i < len(lines):
        line = lines[i]
        out.append(line)
        i += 1
        m = HEADING.match(line)
        if not m:
            continue
        while i < len(lines) and (lines[i].startswith("|") or lines[i] == ""):
            i += 1  # the old table and the blank lines around it
        out += [""] + table_of(hilgate, m.group(1)) + [""]
    open(path, "w", encoding="utf-8").write("\n".join(out))


if __name__ == "__main__":
    main()
