#!/usr/bin/env python3
"""Layering of libcodec's modules (docs/architecture.md, "Layering").

Fails if a source under libcodec/src/<module>/ includes a file by a relative path that leaves
its own directory ("../x.h"): a header shared between modules is an internal header,
t3dv/internal/x.h, so that every cross-module use is spelled as one. Also fails if an
installed header (libcodec/include/t3dv/) includes an internal one.

usage: check_layering.py REPO_ROOT
       check_layering.py --control   (a tree with one violation of each kind: must fail)
"""
import pathlib
import re
import sys
import tempfile

INCLUDE = re.compile(r'^[ \t]*#[ \t]*include\s+"([^"]+)"', re.M)


def violations(root):
    found = []
    src = root / "libcodec" / "src"
    for path in sorted(src.rglob("*")):
        if path.suffix not in (".h", ".cpp", ".c") or not path.is_file():
            continue
        text = path.read_text(encoding="utf-8", errors="replace")
        for m in INCLUDE.finditer(text):
            if m.group(1).startswith("../"):
                line = text.count("\n", 0, m.start()) + 1
                found.append(f"{path.relative_to(root)}:{line}: includes \"{m.group(1)}\" by a "
                             "relative path into another module (make it t3dv/internal/)")
    public = root / "libcodec" / "include" / "t3dv"
    for path in sorted(public.rglob("*.h")):
        text = path.read_text(encoding="utf-8", errors="replace")
        for m in INCLUDE.finditer(text):
            if "internal/" in m.group(1):
                line = text.count("\n", 0, m.start()) + 1
                found.append(f"{path.relative_to(root)}:{line}: an installed header includes the "
                             f"internal \"{m.group(1)}\"")
    return found


def control():
    with tempfile.TemporaryDirectory() as d:
        root = pathlib.Path(d)
        (root / "libcodec/src/a").mkdir(parents=True)
        (root / "libcodec/include/t3dv").mkdir(parents=True)
        (root / "libcodec/src/a/x.cpp").write_text('#include "../b/y.h"\n')
        (root / "libcodec/include/t3dv/p.h").write_text('#include "t3dv/internal/q.h"\n')
        return violations(root)


def main():
    if sys.argv[1:] == ["--control"]:
        found = control()
        if len(found) != 2:
            print(f"control: expected 2 violations, found {len(found)}", file=sys.stderr)
            return 2
    elif len(sys.argv) == 2:
        found = violations(pathlib.Path(sys.argv[1]))
    else:
        print(__doc__, file=sys.stderr)
        return 2
    for v in found:
        print(v, file=sys.stderr)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
