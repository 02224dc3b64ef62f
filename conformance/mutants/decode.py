#!/usr/bin/python3
"""The Python decoder with one mutant applied (conformance/mutants/mutants.py).

usage: decode.py MUTANT IN FRAME OUT.ply [--skim L]      (MUTANT "none": the decoder as it is)

The modules of conformance/pydecoder/ are loaded from their own sources, the mutant's edits
applied to that text (each old text must occur exactly once) and its replacement functions set,
then the decoder's command line runs as t3dv_decode.py would. The decoder itself is untouched."""

import os
import sys
import types

HERE = os.path.dirname(os.path.abspath(__file__))
PYDEC = os.path.join(os.path.dirname(HERE), "pydecoder")
ORDER = ["errors", "container", "chunks", "recon", "subdivision", "decoder", "t3dv_decode"]


class MutantError(Exception):
    pass


def load(mutant):
    """The pydecoder's modules with `mutant` applied, by name."""
    sys.path.insert(0, PYDEC)
    edits = {}
    for mod, old, new in mutant.edits:
        if mod not in ORDER:
            raise MutantError(f"{mutant.name}: no module {mod}")
        edits.setdefault(mod, []).append((old, new))
    modules = {}
    for name in ORDER:
        path = os.path.join(PYDEC, name + ".py")
        with open(path) as f:
            src = f.read()
        for old, new in edits.get(name, []):
            n = src.count(old)
            if n != 1:
                raise MutantError(f"{mutant.name}: the edited text occurs {n} times in "
                                  f"{name}.py (the decoder changed?): {old[:60]!r}")
            src = src.replace(old, new)
        module = types.ModuleType(name)
        module.__file__ = path
        sys.modules[name] = module
        exec(compile(src, path, "exec"), module.__dict__)
        modules[name] = module
    if mutant.replace is not None:
        mutant.replace(modules)
    return modules


def main():
    sys.path.insert(0, HERE)
    import mutants
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    by_name = {m.name: m for m in mutants.MUTANTS}
    by_name["none"] = mutants.Mutant("none", "", "", "", "the decoder unchanged", "")
    if sys.argv[1] not in by_name:
        print(f"decode.py: unknown mutant {sys.argv[1]}", file=sys.stderr)
        return 2
    try:
        modules = load(by_name[sys.argv[1]])
    except MutantError as e:
        print(f"decode.py: {e}", file=sys.stderr)
        return 4
    sys.argv = [os.path.join(PYDEC, "t3dv_decode.py")] + sys.argv[2:]
    return modules["t3dv_decode"].main()


if __name__ == "__main__":
    sys.exit(main())
