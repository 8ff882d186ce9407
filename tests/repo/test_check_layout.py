#!/usr/bin/python3
"""check_layout.py finds each kind of violation in a small repository made for it, and passes
a clean one (so a green run of it on hrad's tree means something)."""

import os
import subprocess
import sys
import tempfile

FAKE_HASH = "1234" + "abc"  # a hash-like word the checker must let pass in CHANGELOG.md
CHECK = os.path.join(os.path.dirname(os.path.abspath(__file__)), "check_layout.py")


def repo(files):
    d = tempfile.mkdtemp()
    for path, text in files.items():
        os.makedirs(os.path.dirname(os.path.join(d, path)) or d, exist_ok=True)
        with open(os.path.join(d, path), "w") as f:
            f.write(text)
    git = ["git", "-C", d, "-c", "user.name=t", "-c", "user.email=t@t"]
    subprocess.run(git + ["init", "-q"], check=True)
    subprocess.run(git + ["add", "-A"], check=True)
    subprocess.run(git + ["commit", "-qm", "first"], check=True)
    # The whole hash: a short one can be all digits (one in 27), which is not a hash-like word.
    return d, subprocess.run(git + ["rev-parse", "HEAD"], capture_output=True, text=True,
                             check=True).stdout.strip()


def check(d):
    r = subprocess.run([sys.executable, CHECK, d], capture_output=True, text=True)
    return r.returncode, r.stdout


def main():
    clean = {"util/a.h": '#include "util/b.h"\n', "scene/s.cpp": '#include "util/a.h"\n',
             "README.md": "# x\n", "CHANGELOG.md": f"- at {FAKE_HASH}\n"}
    d, _ = repo(clean)
    code, out = check(d)
    assert code == 0, out

    d, head = repo({**clean,
                    "util/up.h": '#include "scene/s.h"\n',
                    "kernels/s.cpp": "int x;\n",
                    "hierarchy/long.cpp": "\n" * 801,
                    "README.md": "x\n" * 251})
    with open(os.path.join(d, "util/note.h"), "w") as f:
        f.write(f"// as measured at {head}\n")
    subprocess.run(["git", "-C", d, "add", "util/note.h"], check=True)
    code, out = check(d)
    assert code == 1, out
    for expected in ["util/up.h:1: includes scene/", "s: one name in kernels, scene",
                     "hierarchy/long.cpp:801: 801 lines", "README.md:251: 251 lines",
                     f"util/note.h:1: commit hash {head}"]:
        assert expected in out, (expected, out)
    assert "CHANGELOG" not in out.split("violation")[0].replace("outside CHANGELOG", ""), out
    print("test_check_layout: passed")


if __name__ == "__main__":
    main()
