#!/usr/bin/python3
"""The README's C++ blocks are excerpts of programs that ctest builds and runs: every ```cpp block
must appear, line for line (leading blanks aside), in one of the files given.

    readme_excerpts.py README.md PROGRAM.cpp...
Exit 0 when all do; 1 naming the first line of each block that does not.
"""
import re
import sys


def lines(text):
    return [line.strip() for line in text.splitlines()]


def main(argv):
    if len(argv) < 3:
        sys.stderr.write("usage: readme_excerpts.py README.md PROGRAM.cpp...\n")
        return 2
    readme = open(argv[1], encoding="utf-8").read()
    programs = [lines(open(p, encoding="utf-8").read()) for p in argv[2:]]
    blocks = re.findall(r"```cpp\n(.*?)```", readme, re.S)
    if not blocks:
        print("readme_excerpts: no C++ block in " + argv[1])
        return 1
    failures = 0
    for block in blocks:
        want = lines(block)
        found = any(want == p[i:i + len(want)] for p in programs for i in range(len(p) - len(want) + 1))
        if not found:
            print("FAIL: a README block is not an excerpt of the programs: " + want[0])
            failures += 1
    if failures == 0:
        print("readme_excerpts: %d blocks, each an excerpt of %s" % (len(blocks), " ".join(argv[2:])))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
