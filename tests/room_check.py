#!/usr/bin/python3
"""Checks the one-way arrows between the library's rooms (src/CMakeLists.txt).

Every file under src/ROOM/ and include/flatlattice/ROOM/ may include, of flatlattice, only the
public headers (flatlattice/R/...) and internal headers (R/...) of the rooms R that ROOM builds
on, and of the third-party libraries only those its CMake target links. Internal headers are quoted,
third-party ones in angle brackets (so <ompl/...> is OMPL and "ompl/..." the room); angle includes
with no known prefix are the standard library and POSIX. A quoted include must name its room. The
headers directly in include/flatlattice/ only forward to one room's header, and no public header
includes an internal one (they are not installed).

  room_check.py SOURCE_DIR      check the tree; exit 1 naming every include against an arrow
  room_check.py --self-test     plant one bad include of each kind in a scratch tree (a core file
                                including OMPL, a planner file including the collision room, ...)
                                and check that each is caught, and a clean tree passes
"""
import os
import re
import sys
import tempfile

ROOMS = {
    "core": {"core"},
    "ompl": {"core", "ompl"},
    "planner": {"core", "ompl", "planner"},
    "collision": {"core", "ompl", "collision"},
    "io": {"core", "ompl", "planner", "collision", "io"},
    "flight": {"core", "ompl", "planner", "collision", "io", "flight"},
}
# third-party include prefixes and the rooms whose targets link them
THIRD_PARTY = {
    "Eigen": set(ROOMS),
    "ompl": {"ompl", "planner", "collision", "io", "flight"},
    "boost": {"ompl", "planner", "collision", "io", "flight"},  # through OMPL's headers
    "fcl": {"collision"},
    "octomap": {"collision"},
    "assimp": {"collision"},
    "nanoflann.hpp": {"collision"},
    "yaml-cpp": {"collision", "io"},
    "nlohmann": {"io"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)


def problems(root):
    found = []

    def check(path, room):
        public = os.path.relpath(path, root).startswith("include" + os.sep)
        text = open(path, encoding="utf-8").read()
        for kind, target in INCLUDE.findall(text):
            head = target.split("/")[0]
            parts = target.split("/")
            close = ">" if kind == "<" else '"'
            where = f"{os.path.relpath(path, root)}: #include {kind}{target}{close}"
            if head == "flatlattice":
                if len(parts) != 3 or parts[1] not in ROOMS:
                    found.append(f"{where}: name the room (flatlattice/ROOM/{parts[-1]})")
                elif parts[1] not in ROOMS[room]:
                    found.append(f"{where}: the {room} room does not build on {parts[1]}")
            elif kind == '"' and head in ROOMS:  # internal headers are quoted, OMPL's are not
                if public:
                    found.append(f"{where}: a public header includes an internal one (not installed)")
                elif head not in ROOMS[room]:
                    found.append(f"{where}: the {room} room does not build on {head}")
            elif head in THIRD_PARTY:
                if room not in THIRD_PARTY[head]:
                    found.append(f"{where}: the {room} room does not link {head}")
            elif kind == '"':
                found.append(f"{where}: a quoted include names its room (ROOM/{target})")

    for room in ROOMS:
        for top in (os.path.join(root, "src", room), os.path.join(root, "include", "flatlattice", room)):
            if not os.path.isdir(top):
                found.append(f"{os.path.relpath(top, root)}: the room's folder is missing")
                continue
            for dirpath, _, names in os.walk(top):
                for name in sorted(names):
                    if name.endswith((".h", ".cpp", ".inc")):
                        check(os.path.join(dirpath, name), room)
    public = os.path.join(root, "include", "flatlattice")
    for name in sorted(os.listdir(public)):
        path = os.path.join(public, name)
        if os.path.isfile(path):
            targets = INCLUDE.findall(open(path, encoding="utf-8").read())
            ok = len(targets) == 1 and re.fullmatch(r"flatlattice/(\w+)/" + re.escape(name), targets[0][1])
            if not ok or targets[0][1].split("/")[1] not in ROOMS:
                found.append(f"include/flatlattice/{name}: must forward to flatlattice/ROOM/{name} only")
    for entry in sorted(os.listdir(os.path.join(root, "src"))):
        if os.path.isfile(os.path.join(root, "src", entry)) and entry != "CMakeLists.txt":
            found.append(f"src/{entry}: outside every room")
    return found


def self_test():
    cases = {
        "core including OMPL": ("src/core/Bad.cpp", "#include <ompl/base/State.h>\n", "does not link ompl"),
        "planner including collision": ("src/planner/Bad.cpp", '#include "flatlattice/collision/Body.h"\n',
                                        "does not build on collision"),
        "an unnamed quoted include": ("src/ompl/Bad.cpp", '#include "Validate.h"\n', "names its room"),
        "a flat public path inside": ("src/io/Bad.cpp", '#include "flatlattice/Scene.h"\n', "name the room"),
        "a file outside the rooms": ("src/Stray.cpp", "", "outside every room"),
        "a public header including an internal one": ("include/flatlattice/core/Bad.h", '#include "core/Validate.h"\n',
                                                      "not installed"),
    }
    failures = 0
    for what, (rel, text, expected) in cases.items():
        with tempfile.TemporaryDirectory() as root:
            for room in ROOMS:
                os.makedirs(os.path.join(root, "src", room))
                os.makedirs(os.path.join(root, "include", "flatlattice", room))
            with open(os.path.join(root, "src", "core", "Good.cpp"), "w") as f:
                f.write('#include "flatlattice/core/Good.h"\n#include "core/Validate.h"\n#include <Eigen/Core>\n'
                        "#include <vector>\n")
            clean = problems(root)
            with open(os.path.join(root, rel), "w") as f:
                f.write(text)
            found = problems(root)
            if clean or len(found) != 1 or expected not in found[0]:
                print(f"self-test: {what}: expected one problem with '{expected}', got {clean + found}")
                failures += 1
    print(f"self-test: {len(cases) - failures} of {len(cases)} cases caught")
    return 1 if failures else 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    found = problems(sys.argv[1])
    for line in found:
        print(line)
    print(f"room_check: {len(found)} include(s) against the arrows")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
