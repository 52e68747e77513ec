#!/usr/bin/env python3
"""Every ```toml block of README.md and docs/*.md passes `hilgate check`.

Each block is written to a scratch directory that holds a copy of examples/, so a block may `include` or
name the shipped files (demo.toml, can_dbc.dbc ...) as a bench file beside them would. A block that is
deliberately a fragment is fenced as ```toml fragment; docs/testing.md says when that is allowed.
"""
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

HILGATE = os.environ["HILGATE"]
SOURCE = pathlib.Path(os.environ["HILGATE_SOURCE_DIR"])
FENCE = re.compile(r"^(\s*)```(\S*)\s*(.*)$")


def blocks(path):
    """(line, info, text) of each fenced block; a block indented in a list item loses its indent."""
    out, inside, start, info, body, indent = [], False, 0, "", [], ""
    for n, line in enumerate(path.read_text(encoding="utf-8").split("\n"), 1):
        m = FENCE.match(line)
        if not inside and m and m.group(2):
            inside, start, body, indent = True, n, [], m.group(1)
            info = (m.group(2) + " " + m.group(3)).strip()
        elif inside and line.strip().startswith("```"):
            inside = False
            out.append((start, info, "\n".join(body) + "\n"))
        elif inside:
            body.append(line[len(indent):] if line.startswith(indent) else line)
    return out


def main():
    pages = [SOURCE / "README.md"] + sorted((SOURCE / "docs").glob("*.md"))
    failures, checked, fragments = [], 0, []
    with tempfile.TemporaryDirectory(prefix="hilgate-doc-examples-") as tmp:
        work = pathlib.Path(tmp)
        for f in (SOURCE / "examples").iterdir():
            if f.is_file():
                shutil.copy(f, work / f.name)
        for page in pages:
            for line, info, text in blocks(page):
                where = f"{page.relative_to(SOURCE)}:{line}"
                if info == "toml fragment":
                    fragments.append(where)
                    continue
                if info.split(" ")[0] != "toml":
                    continue
                if info != "toml":
                    failures.append(f"{where}: unknown fence '{info}' (toml or toml fragment)")
                    continue
                file = work / f"doc-{page.stem}-{line}.toml"
                file.write_text(text, encoding="utf-8")
                env = dict(os.environ, HILGATE_MQTT_PASSWORD="doc-example")
                r = subprocess.run([HILGATE, "check", str(file)], capture_output=True, text=True, cwd=work,
                                   env=env, timeout=60)
                checked += 1
                if r.returncode != 0:
                    failures.append(f"{where}: hilgate check exit {r.returncode}: {r.stderr.strip()}")
    print(f"{checked} toml blocks checked, {len(fragments)} fragments: {', '.join(fragments) or 'none'}")
    if checked == 0:
        failures.append("no ```toml block found: the extraction is broken")
    for f in failures:
        print("FAIL " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
