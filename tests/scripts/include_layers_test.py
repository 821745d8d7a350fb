#!/usr/bin/env python3
"""The README's Layout table against the code: every `#include "folder/..."` in a library folder
names that folder or one the table says it depends on (directly or through those), so the table
cannot drift from the includes and no layer reaches up. Also checks that the check can fail: a
made-up include of app/ from stats/ must be reported.

    include_layers_test.py SOURCE_DIR
"""
import re
import sys
from pathlib import Path

INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/', re.MULTILINE)
ROW = re.compile(r"^\| `([a-z_]+)/` \|.*\|\s*([^|]*?)\s*\|\s*$")


def layers(readme: str) -> dict[str, set[str]]:
    """folder -> the folders it may include directly, from the Layout table."""
    section = readme.split("\n## Layout\n", 1)[1].split("\n## ", 1)[0]
    table = {}
    for line in section.splitlines():
        m = ROW.match(line)
        if m:
            table[m[1]] = set(re.findall(r"`([a-z_]+)/`", m[2]))
    return table


def allowed(table: dict[str, set[str]], folder: str) -> set[str]:
    """The folder itself and everything below it, through the table's arrows."""
    seen, todo = {folder}, [folder]
    while todo:
        for below in table.get(todo.pop(), ()):
            if below not in seen:
                seen.add(below)
                todo.append(below)
    return seen


def violations(table: dict[str, set[str]], files: dict[str, str]) -> list[str]:
    """'path: includes X/ (FOLDER/ may include ...)' for each include the table does not allow;
    files maps a path relative to the source folder to its text."""
    out = []
    for path, text in sorted(files.items()):
        folder = path.split("/", 1)[0]
        ok = allowed(table, folder)
        for included in INCLUDE.findall(text):
            if included in table and included not in ok:
                out.append(f"{path}: includes {included}/ ({folder}/ may include {', '.join(sorted(ok))})")
    return out


def main() -> int:
    source = Path(sys.argv[1])
    table = layers((source / "README.md").read_text())
    if len(table) < 7:
        print(f"include_layers: the README's Layout table has {len(table)} folder rows, expected the 7 "
              "library and face folders", file=sys.stderr)
        return 1
    files = {str(p.relative_to(source)): p.read_text()
             for folder in table for p in (source / folder).rglob("*")
             if p.suffix in (".cpp", ".hpp") and p.is_file()}
    found = violations(table, files)
    for v in found:
        print("include_layers: " + v, file=sys.stderr)
    # The check itself: a stats/ file that included app/, or the science (lab/) a job (jobs/),
    # would be caught.
    for planted_path, planted_include in (("stats/planted.cpp", "app/cli.hpp"), ("lab/planted.cpp", "jobs/farm.hpp")):
        if len(violations(table, {planted_path: f'#include "{planted_include}"\n'})) != 1:
            print(f"include_layers: a planted {planted_path} -> {planted_include} include was not reported",
                  file=sys.stderr)
            return 1
    print(f"include_layers: {len(files)} files in {', '.join(sorted(table))}: every include follows the "
          f"Layout table ({'no' if not found else len(found)} violations)")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
