#!/usr/bin/env python3
"""The layer rules, checked over every #include line of src/ and include/.

A file belongs to the layer of its directory (src/<layer>/, include/handsim/<layer>/). It
may include the public headers of the layers listed for its own layer below, its layer's
private headers by a quoted name in the same directory, and the libraries listed for it.
Public headers name no third-party library but Eigen. The CMake targets enforce the same
rules by what they link; this test also catches an include that a transitive link would
let through.

usage: layers_test.py SOURCE_DIR     exits 1 and lists every violation
"""
import pathlib
import re
import sys

# Layer -> the layers whose public headers it may include (besides its own).
LAYERS = {
    "gfo": set(),
    "model": set(),
    "sim": {"model"},
    "render": set(),
    "control": {"model", "gfo"},
    "scenario": {"gfo", "model", "sim", "control", "render"},
    "cli": {"gfo", "model", "control", "scenario"},
    "python": {"gfo", "model", "control", "scenario"},  # the Python module's bindings
}
# Third-party headers (by the first component of <...>) and where they may appear.
# Everything in the standard library is allowed everywhere.
LIBRARIES = {
    "Eigen": set(LAYERS),
    "ode": {"sim"},
    "GL": {"render"},
    "png.h": {"render"},
    "dlfcn.h": {"render"},  # the GL module, loaded on first use
    "yaml-cpp": {"scenario"},
    "nlohmann": {"scenario", "cli"},
    "re2": {"scenario"},
    "urdf_parser": {"scenario"},  # hands from URDF files (urdfdom)
    "console_bridge": {"scenario"},  # urdfdom's messages
    "sys": {"scenario"},  # POSIX files and processes: the run directory, ffmpeg
    "pybind11": {"python"},
}
# Private (src/) files only: public headers may name no library but Eigen.
PUBLIC_LIBRARIES = {"Eigen"}
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def layer_of(rel: pathlib.PurePosixPath):
    parts = rel.parts
    if parts[0] == "src" and len(parts) > 2:
        return parts[1], False
    if parts[:2] == ("include", "handsim") and len(parts) > 3:
        return parts[2], True
    if parts[:2] == ("include", "handsim") and len(parts) == 3:
        return None, True  # include/handsim/*.h: only the generated version.h
    return None, False


def check(root: pathlib.Path):
    problems = []
    files = sorted(p for d in ("src", "include") for p in (root / d).rglob("*")
                   if p.suffix in (".h", ".cpp"))
    if not files:
        return [f"{root}: no sources found"]
    for path in files:
        rel = pathlib.PurePosixPath(path.relative_to(root).as_posix())
        layer, public = layer_of(rel)
        if layer not in LAYERS:
            problems.append(f"{rel}: not in a known layer ({', '.join(sorted(LAYERS))})")
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            bracket, name = m.groups()
            where = f"{rel}:{number}: {layer}"
            if name.startswith("handsim/"):
                target = name.split("/")[1]
                if target.endswith(".h"):
                    if target != "version.h":
                        problems.append(f"{where} includes {name}: not a layer's header")
                elif target != layer and target not in LAYERS[layer]:
                    problems.append(f"{where} includes {name}: {layer} may not use {target}")
                continue
            if bracket == '"':
                if public:
                    problems.append(f"{where} includes private \"{name}\" from a public header")
                elif "/" in name or not (path.parent / name).exists():
                    problems.append(f"{where} includes \"{name}\": private headers are named "
                                    "from their own directory")
                continue
            first = name.split("/")[0]
            if first in LIBRARIES:
                if layer not in LIBRARIES[first]:
                    problems.append(f"{where} includes <{name}>: {layer} may not use {first}")
                elif public and first not in PUBLIC_LIBRARIES:
                    problems.append(f"{where} includes <{name}> in a public header")
            elif "/" in name or name.endswith(".hpp"):
                problems.append(f"{where} includes <{name}>: an unknown library")
    return problems


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    problems = check(pathlib.Path(sys.argv[1]))
    for p in problems:
        print(p)
    if problems:
        sys.exit(1)
    print("layers: every #include keeps to its layer")


if __name__ == "__main__":
    main()
