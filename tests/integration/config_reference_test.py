#!/usr/bin/env python3
"""docs/configuration.md documents exactly the keys the parser accepts, with the parser's type and default.

The parser checks every table's keys against bridge/config/config_keys.cpp (check_table_keys takes a table
id, there is no other way to accept a key), and `hilgate help config --keys` prints that list. Here each
"### `ID`" section of the page must hold the rows `hilgate help config ID --markdown` prints: a key the
parser accepts that is missing, a documented key or table it does not accept, or a row whose type,
default, unit or meaning differs fails. A new table ([web], say) means a new section.
"""
import os
import pathlib
import re
import subprocess
import sys

HILGATE = os.environ["HILGATE"]
PAGE = pathlib.Path(os.environ["HILGATE_SOURCE_DIR"]) / "docs" / "configuration.md"
HEADING = re.compile(r"^### `([^`]+)`")
ROW = re.compile(r"^\| `([^`]+)` \|")


def hilgate(*args, check=True):
    return subprocess.run([HILGATE, *args], capture_output=True, text=True, check=check, timeout=30)


def documented():
    """{table id: [row lines]} from the page."""
    sections, current = {}, None
    for line in PAGE.read_text(encoding="utf-8").split("\n"):
        m = HEADING.match(line)
        if m:
            current = m.group(1)
            if current in sections:
                raise SystemExit(f"FAIL docs/configuration.md: section `{current}` twice")
            sections[current] = []
        elif line.startswith("## ") or line.startswith("### "):
            current = None
        elif current and ROW.match(line):
            sections[current].append(line)
    return sections


def main():
    failures = []
    accepted = {}
    for line in hilgate("help", "config", "--keys").stdout.splitlines():
        table, key = line.split(" ")
        accepted.setdefault(table, []).append(key)
    listing = hilgate("help", "config").stdout
    tables = [l.split()[0] for l in listing.splitlines()[2:] if l.startswith("  ")]
    if len(tables) < 40 or "bench" not in tables or "sensor.gnss" not in tables:
        failures.append(f"`hilgate help config` lists {len(tables)} tables: the listing is broken")
    docs = documented()
    for table in tables:
        if table not in docs:
            failures.append(f"table `{table}` is accepted but has no '### `{table}`' section")
            continue
        want = [r for r in hilgate("help", "config", table, "--markdown").stdout.splitlines() if ROW.match(r)]
        have = docs[table]
        want_keys = [ROW.match(r).group(1) for r in want]
        have_keys = [ROW.match(r).group(1) for r in have]
        for k in want_keys:
            if k not in have_keys:
                failures.append(f"`{table}`: key '{k}' is accepted but not documented")
        for k in have_keys:
            if k not in want_keys:
                failures.append(f"`{table}`: key '{k}' is documented but not accepted")
        for w in want:
            k = ROW.match(w).group(1)
            h = [r for r in have if ROW.match(r).group(1) == k]
            if h and h[0] != w:
                failures.append(f"`{table}`: row of '{k}' differs from the parser's list:\n  page:   {h[0]}\n"
                                f"  parser: {w}")
        if sorted(accepted.get(table, [])) != sorted(want_keys):
            failures.append(f"`{table}`: --keys and --markdown disagree")
    for table in docs:
        if table not in tables:
            failures.append(f"section `{table}` documents a table the parser does not have")
    # Every table id the parsers check keys against exists (a typo there would throw at run time).
    source = PAGE.parent.parent
    for f in sorted((source / "bridge").rglob("*.cpp")):
        for call in re.finditer(r"check_table_keys\([^{;]*\{([^}]*)\}", f.read_text(encoding="utf-8")):
            for table in re.findall(r'"([^"]+)"(?!\s*\+)', call.group(1)):
                if table not in tables and not table.endswith("."):
                    failures.append(f"{f.relative_to(source)}: check_table_keys names table '{table}', "
                                    "which bridge/config/config_keys.cpp does not have")
    bad = hilgate("help", "config", "no-such-table", check=False)
    if bad.returncode != 2 or "no configuration table 'no-such-table'" not in bad.stderr:
        failures.append(f"an unknown table: exit {bad.returncode}, {bad.stderr.strip()!r}")
    total = sum(len(v) for v in accepted.values())
    print(f"{len(tables)} tables, {total} keys checked against docs/configuration.md")
    for f in failures:
        print("FAIL " + f)
    if failures:
        print("(after changing bridge/config/config_keys.cpp: tools/docs/config_tables.py build/hilgate)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
