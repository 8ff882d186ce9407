#!/usr/bin/python3
"""The repository's layout rules (docs/design.md, "Layering"), checked on the source tree.

    tests/repo/check_layout.py [ROOT]

1. An `#include "F/..."` in a stage folder names a stage at or left of its own (apps/, python/,
   tests/, benchmarks/ may include any stage). CMake's include roots enforce this for what is
   compiled; this also covers headers no translation unit includes yet.
2. No two source files of one name (without extension) in two stage folders: a name says which
   layer a file is in.
3. No library source (a stage folder's .h or .cpp) over MAX_LINES lines.
4. README.md at most README_LINES lines.
5. No commit hash in the documents, the sources or the scripts, except CHANGELOG.md and the
   results files (experiments/results/, papers/*/README.md), which record what was measured
   where. A hash is a hex word of 7 to 40 digits, with a letter and a digit, that names a
   commit of the repository's history, or (in a shallow clone, which lacks the history) one
   after "commit", "at", "since", "before", "after" or "revision", or in parentheses or
   backquotes.

Prints each violation as FILE:LINE: what, and exits 1 if there is any (77, skipped, outside a
git checkout).
"""

import os
import re
import subprocess
import sys

STAGES = ["util", "scene", "kernels", "hierarchy", "solvers", "render", "reference", "experiments"]
MAX_LINES = 800
README_LINES = 250
HASH = re.compile(
    r"(?:\b(?:commit|at|since|before|after|revision|rev\.?)\s+|[(`])([0-9a-f]{7,40})\b")


def tracked(root):
    run = subprocess.run(["git", "-C", root, "ls-files"], capture_output=True, text=True)
    if run.returncode != 0:
        print(f"check_layout: skipped: {root} is not a git checkout ({run.stderr.strip()})")
        sys.exit(77)
    out = run.stdout
    return [p for p in out.splitlines() if os.path.isfile(os.path.join(root, p))]


WORD = re.compile(r"\b[0-9a-f]{7,40}\b")


def is_hexword(word):
    return re.search(r"[a-f]", word) and re.search(r"[0-9]", word)


def commits(root, words):
    """The words that name a commit of the repository."""
    words = sorted(words)
    out = subprocess.run(["git", "-C", root, "cat-file", "--batch-check"],
                         input="".join(w + "\n" for w in words), capture_output=True,
                         text=True, check=True).stdout.splitlines()
    return {w for w, line in zip(words, out) if line.split()[1:2] == ["commit"]}


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                           os.path.join(os.path.dirname(__file__), "..", ".."))
    files = tracked(root)
    bad = []
    names = {}
    candidates = []  # (file, line, word, after a word that introduces a commit)
    for path in files:
        top = path.split("/", 1)[0]
        full = os.path.join(root, path)
        if top in STAGES and path.count("/") == 1 and path.endswith((".h", ".cpp")):
            stem = os.path.splitext(os.path.basename(path))[0]
            names.setdefault(stem, set()).add(top)
            with open(full, encoding="utf-8", errors="replace") as f:
                lines = f.readlines()
            if len(lines) > MAX_LINES:
                bad.append(f"{path}:{len(lines)}: {len(lines)} lines, more than {MAX_LINES}")
            rank = STAGES.index(top)
            for i, line in enumerate(lines, 1):
                m = re.match(r'\s*#\s*include\s+"([a-z_]+)/', line)
                if m and m.group(1) in STAGES and STAGES.index(m.group(1)) > rank:
                    bad.append(f"{path}:{i}: includes {m.group(1)}/, a stage right of {top}/")
        if path == "README.md":
            with open(full, encoding="utf-8") as f:
                n = sum(1 for _ in f)
            if n > README_LINES:
                bad.append(f"README.md:{n}: {n} lines, more than {README_LINES}")
        if (path == "CHANGELOG.md" or path.startswith("experiments/results/") or
                re.fullmatch(r"papers/[^/]+/README\.md", path) or
                path.startswith(("tests/fuzz/", "tests/data/", "experiments/figures/")) or "/figures/" in path or
                not path.endswith((".md", ".h", ".cpp", ".py", ".txt", ".sh", ".json")) and
                not path.startswith(("scripts/", "experiments/regenerate"))):
            continue
        with open(full, encoding="utf-8", errors="replace") as f:
            for i, line in enumerate(f, 1):
                for m in WORD.finditer(line):
                    if is_hexword(m.group(0)):
                        candidates.append((path, i, m.group(0), False))
                for m in HASH.finditer(line):
                    if is_hexword(m.group(1)):
                        candidates.append((path, i, m.group(1), True))
    known = commits(root, {c[2] for c in candidates})
    seen = set()
    for path, i, word, in_context in candidates:
        if (word in known or in_context) and (path, i, word) not in seen:
            seen.add((path, i, word))
            bad.append(f"{path}:{i}: commit hash {word} outside CHANGELOG.md and the results "
                       "files")
    for stem, where in sorted(names.items()):
        if len(where) > 1:
            bad.append(f"{stem}: one name in {', '.join(sorted(where))} (names say the layer)")
    for b in bad:
        print(b)
    print(f"check_layout: {len(files)} files, {len(bad)} violation(s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
