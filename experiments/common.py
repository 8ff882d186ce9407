#!/usr/bin/python3
"""Shared helpers of the experiment scripts: running hrad with its cost measured, atomic
files, the git revision, references made once and reused, reading error figures out of a
run's manifest, and paths written portably into the files the repository keeps (portable).

Time: `stats.seconds.total` is hrad's own wall clock. On a shared machine wall time grows
with the load, so every run also records the CPU seconds of its process (user + system,
from wait4); with --threads 1 that is the time the run would take on an idle core.
"""

import hashlib
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Where the system puts temporary folders (tempfile.mkdtemp, TemporaryDirectory), and /tmp.
_TEMPORARY_ROOTS = sorted({tempfile.gettempdir().rstrip("/"), "/tmp"}, key=len, reverse=True)


def _portable_text(text, temporary):
    """portable() of one string: the checkout's folder taken out of every path in it, and the
    temporary folders written <tmp>."""
    for folder in temporary:
        text = text.replace(folder.rstrip("/") + "/", "<tmp>/")
    text = text.replace(REPO + "/", "")
    for root in _TEMPORARY_ROOTS:
        # A path that starts at the temporary root (after a blank, =, a quote or nothing): its
        # first folder there is the run's own (TMP/tmpab12cd/solve.json -> <tmp>/solve.json).
        text = re.sub(r"(?<![^\s=:'\"(,])" + re.escape(root) + r"/(?:[^/\s'\"]+/)?", "<tmp>/",
                      text)
    return text


def portable(value, temporary=()):
    """value (a string, or lists and dicts of them) as a file kept in the repository should
    record it, without what is particular to one machine: the repository's own folder is taken
    out of every path (REPO/build/hrad -> build/hrad), each folder of `temporary` and any
    folder under the system's temporary root becomes <tmp> (TMP/tmpab12cd/solve.json ->
    <tmp>/solve.json), and a string that is one absolute path elsewhere becomes relative to the
    repository root (../shared/scenes/mgf/classroom.mgf). Dictionary keys are kept. A command
    is best given as its list of arguments, so that each absolute path in it is one string."""
    temporary = [temporary] if isinstance(temporary, str) else list(temporary)
    if isinstance(value, dict):
        return {k: portable(v, temporary) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [portable(v, temporary) for v in value]
    if not isinstance(value, str):
        return value
    text = _portable_text(value, temporary)
    if os.path.isabs(text) and not any(c.isspace() for c in text):
        text = os.path.relpath(text, REPO)
    return text


def fail(message):
    """An input error: say what is wrong and exit with status 2, as hrad does."""
    print(f"{os.path.basename(sys.argv[0])}: error: {message}", file=sys.stderr)
    sys.exit(2)


def write_json_atomic(path, obj):
    """Writes JSON to a temporary in the same folder, then renames it into place: a reader
    (or a resumed sweep) sees the whole file or none."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".json", dir=folder)
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(obj, f, indent=1, sort_keys=True)
            f.write("\n")
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def read_json(path):
    with open(path) as f:
        return json.load(f)


def git_revision(repo=REPO):
    """{"revision": sha, "dirty": bool}: uncommitted changes make a run irreproducible from
    the revision alone, so the manifest says so."""
    try:
        rev = subprocess.run(["git", "-C", repo, "rev-parse", "HEAD"], capture_output=True,
                             text=True, check=True).stdout.strip()
        status = subprocess.run(["git", "-C", repo, "status", "--porcelain", "--untracked-files=no"],
                                capture_output=True, text=True, check=True).stdout
        return {"revision": rev, "dirty": bool(status.strip())}
    except (OSError, subprocess.CalledProcessError):
        return {"revision": None, "dirty": None}


def file_sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def load_average():
    try:
        return list(os.getloadavg())
    except OSError:
        return None


# Children being run, so that an interrupt can end them (and only them).
_children = set()


def terminate_children():
    """SIGTERM to every hrad this process started and is still waiting for; hrad removes its
    uncommitted temporaries on SIGTERM."""
    for p in list(_children):
        try:
            p.send_signal(signal.SIGTERM)
        except OSError:
            pass


def run_measured(command, stdout_path=None, stderr_path=None, timeout=None):
    """Runs a command; returns {"returncode", "wall_seconds", "cpu_seconds", "user_seconds",
    "system_seconds", "max_rss_bytes", "timed_out"}. The CPU time and peak resident size are
    the child's own (wait4), whatever else the machine runs."""
    out = open(stdout_path, "w") if stdout_path else subprocess.DEVNULL
    err = open(stderr_path, "w") if stderr_path else subprocess.DEVNULL
    try:
        start = time.monotonic()
        p = subprocess.Popen(command, stdout=out, stderr=err)
        _children.add(p)
        timed_out = False
        try:
            while True:
                pid, status, usage = os.wait4(p.pid, os.WNOHANG)
                if pid == p.pid:
                    break
                if timeout is not None and time.monotonic() - start > timeout and not timed_out:
                    timed_out = True
                    p.send_signal(signal.SIGTERM)
                time.sleep(0.02)
        finally:
            _children.discard(p)
        wall = time.monotonic() - start
        p.returncode = os.waitstatus_to_exitcode(status)
        return {"returncode": p.returncode, "wall_seconds": wall,
                "cpu_seconds": usage.ru_utime + usage.ru_stime, "user_seconds": usage.ru_utime,
                "system_seconds": usage.ru_stime, "max_rss_bytes": usage.ru_maxrss * 1024,
                "timed_out": timed_out}
    finally:
        for f in (out, err):
            if f is not subprocess.DEVNULL:
                f.close()


def make_reference(hrad, scene, kind, out, options=(), threads=2, log=print):
    """A reference file made once and reused: `out` is kept with a sidecar that records the
    command; a file made by another command (or another hrad binary) is made again. Returns
    the sidecar: the command, its cost and the reference's own settings and cost."""
    command = [hrad, "reference", scene, "--kind", kind, "--out", out,
               "--threads", str(threads)] + [str(o) for o in options]
    sidecar_path = out + ".made.json"
    key = {"command": command[1:], "hrad_sha256": file_sha256(hrad)}
    if os.path.exists(out) and os.path.exists(sidecar_path):
        sidecar = read_json(sidecar_path)
        if sidecar.get("key") == key:
            log(f"reference {out}: reused")
            return sidecar
    log(f"reference {out}: making ({' '.join(command[1:])})")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    stderr_path = out + ".stderr.txt"
    cost = run_measured(command, stderr_path=stderr_path)
    if cost["returncode"] != 0:
        with open(stderr_path) as f:
            fail(f"hrad reference failed (status {cost['returncode']}): {f.read().strip()}")
    ref = read_json(out)
    sidecar = {"key": key, "command": command, "measured": cost, "load_average": load_average(),
               "kind": ref.get("kind"), "settings": ref.get("settings"), "cost": ref.get("cost")}
    write_json_atomic(sidecar_path, sidecar)
    log(f"reference {out}: {cost['wall_seconds']:.1f} s wall, {cost['cpu_seconds']:.1f} s CPU")
    return sidecar


def obj_face_names(obj):
    """The comment line before each `f` line of an OBJ file, in face order: the faces' names
    in the project's generated scenes."""
    names, last = [], None
    with open(obj) as f:
        for line in f:
            if line.startswith("#"):
                last = line[1:].strip()
            elif line.startswith("f "):
                names.append(last)
    return names


def lookup(obj, dotted):
    """obj["a"]["b"]... for "a.b...", None where a key is missing or the value is null."""
    for key in dotted.split("."):
        if not isinstance(obj, dict) or key not in obj:
            return None
        obj = obj[key]
    return obj


# Error figures by short name: the path in a manifest's "error" object (hrad solve
# --reference; reference/error_metrics.h). A hierarchical run's error is that of B at the
# points by the final gather (solvers/final_gather.h), with "leaves" the same of its leaves'
# constants; a flat run's, or one at --gather-rays 0, is its leaves' already (error_of).
ERRORS = {
    "reflected-L1": ("reflected.L1.luminance", "L1 error of B - E (luminance)"),
    "L1": ("L1.luminance", "L1 error of B (luminance)"),
    "leaves-reflected-L1": ("leaves.reflected.L1.luminance",
                            "L1 error of B - E at the leaves' constants (luminance)"),
    "leaves-L1": ("leaves.L1.luminance", "L1 error of B at the leaves' constants (luminance)"),
    "reflected-L2": ("reflected.L2.luminance", "L2 error of B - E (luminance)"),
    "L2": ("L2.luminance", "L2 error of B (luminance)"),
    "Linf": ("Linf.luminance", "Linf error of B (luminance)"),
}
NOISE = {"reflected-L1": "reflected.noise.L1.luminance", "L1": "noise.L1.luminance",
         "reflected-L2": "reflected.noise.L2.luminance", "L2": "noise.L2.luminance",
         "leaves-reflected-L1": "reflected.noise.L1.luminance",
         "leaves-L1": "noise.L1.luminance"}


def error_of(manifest, path):
    """The run's figure at `path` in its "error" object; a "leaves." figure of a run without
    a final gather (flat, or --gather-rays 0) is its own error, which is its leaves'."""
    error = manifest.get("error")
    if path.startswith("leaves.") and isinstance(error, dict) and "leaves" not in error:
        path = path[len("leaves."):]
    return lookup(error, path)


def load_runs(run_dir, statuses=("ok",)):
    """Every finished run of a run folder whose status is one of `statuses` (default: the
    successful ones), as manifests."""
    runs_dir = os.path.join(run_dir, "runs")
    if not os.path.isdir(runs_dir):
        fail(f"{run_dir}: no runs/ folder (not a sweep's run folder)")
    runs = []
    for name in sorted(os.listdir(runs_dir)):
        path = os.path.join(runs_dir, name, "manifest.json")
        if os.path.exists(path):
            m = read_json(path)
            if m.get("status") in statuses:
                runs.append(m)
    return runs


def study_program(hrad, build, name):
    """The path of the study program study_NAME (experiments/studies/NAME.cpp): in the build
    folder `build`, or beside the hrad executable; exits with a message if it is not built."""
    folder = build or os.path.dirname(os.path.abspath(hrad))
    path = os.path.join(folder, "study_" + name)
    if not os.access(path, os.X_OK):
        sys.exit("%s not found: build the target study_%s (cmake --build BUILD --target "
                 "study_%s) or give --build" % (path, name, name))
    return path


def import_hrad(hrad, build=None):
    """The Python module hrad built beside the hrad executable (BUILD/python), imported; exits
    with a message if it is not built."""
    folder = os.path.join(build or os.path.dirname(os.path.abspath(hrad)), "python")
    sys.path.insert(0, folder)
    try:
        import hrad as module
    except ImportError as e:
        sys.exit("%s: the Python module hrad is not built there (cmake --build BUILD --target "
                 "hrad_python): %s" % (folder, e))
    return module


# How a curve names the clustering mode of its runs (hrad solve --clustering).
CLUSTERING_LABELS = {"oriented": "oriented clustering", "isotropic": "isotropic clustering",
                     "none": "no clustering"}
# A configuration with --exposure-rays 0 (the clusters' surfaces alike): a curve of its own.
NO_EXPOSURE_LABEL = "no exposure"


def curve_label(config):
    """One curve per method and oracle; the flat method's factors by the adaptive kernel
    ("flat") or by the hierarchy's link rule ("flat, link rule": --flat-quadrature N > 0).
    A hierarchical configuration that names its clustering mode is a curve of its own for
    each mode ("hierarchical BF, oriented clustering", "hierarchical BF, no clustering");
    one that leaves it at hrad's default keeps the plain label."""
    if config["method"] == "flat":
        return "flat, link rule" if int(config.get("flat-quadrature", 0)) > 0 else "flat"
    label = f"hierarchical {config.get('oracle', 'bf').upper()}"
    if "clustering" in config:
        mode = str(config["clustering"])
        label += ", " + CLUSTERING_LABELS.get(mode, f"clustering {mode}")
    if str(config.get("exposure-rays", "")) == "0":
        label += ", " + NO_EXPOSURE_LABEL
    return label
