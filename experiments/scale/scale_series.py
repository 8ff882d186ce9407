#!/usr/bin/python3
"""Scale series (issue 13): the cost of hrad solve against the scene's face count, per
clustering mode.

The scenes are the generated halls with n boxes (experiments/scale_scene.h), written by
study_write_scale_scene (found beside --hrad), or with --family dense the dense halls of
experiments/dense_hall.h (study_write_dense_hall), for each target face count: a closed hall tiled
into quads, lamps in its ceiling, boxes on a jittered grid at a constant density, so that only
the size changes from one point to the next. Each size is solved once per clustering mode,

    hrad solve SCENE --json FILE --threads T [--clustering MODE] [EXTRA...]

where the mode `default` passes no --clustering at all (hrad's own default; the only mode an
hrad without clustering can run). Each run is measured from outside (wall and CPU seconds,
peak resident size, by wait4) and its JSON gives the seconds per phase (stats.seconds), links,
elements, hrad's own peak memory, the power balance. A run stopped by --timeout or failing is
recorded as such (and drawn as a cross), not dropped; one hrad does not trust (exit status 3)
keeps its numbers and is drawn as an open square.

Outputs in DIR: scale.csv (one row a run), scale.json (the settings, their paths relative to the
repository root and temporary folders written <tmp>, the rows, and per mode the
least-squares log-log slopes of wall time, CPU time, links, elements and memory against faces,
over the sizes >= 10^4 if at least two of them finished, else over all), scale.png / .pdf (time
per phase and in all, memory, links against faces, log-log, one line style per mode, slopes in
the legends, reference slopes 1 and 2 dotted). Runs live in DIR/runs/ID/ (solve.json, hrad's
whole output; stderr.txt; run.json, written atomically when the run ends), the scenes in
DIR/scenes/. A run is finished if and only if its run.json exists: the same command again
redoes nothing finished (failed and timed-out runs only with --retry-failed); Ctrl-C or SIGTERM
stops the run in flight and leaves no run.json for it. ID names the size and mode plus a hash
of the scene file's content, the threads and the extra options, so a changed scene generator
or other options make new runs.

Usage: experiments/scale/scale_series.py --hrad PATH --out DIR [--faces 1000,3000,...]
           [--clustering default|none,isotropic,oriented] [--threads 2] [--timeout S]
           [--extra "OPTS"] [--seed N] [--family hall|dense] [--retry-failed] [--plot-only]
"""
import argparse
import csv
import datetime
import hashlib
import json
import math
import os
import re
import shlex
import signal
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import common  # noqa: E402

DEFAULT_FACES = [1000, 3000, 10000, 30000, 100000, 300000, 1000000]
MODES = ["default", "none", "isotropic", "oriented"]  # default: no --clustering flag
PHASES = ["linking", "refinement", "visibility", "solve", "push_pull"]
# Slopes are fitted from this size up (the small sizes are dominated by fixed costs) when at
# least two finished runs are there; otherwise over every finished run.
FIT_FROM = 10000
FITTED = ["wall_seconds", "cpu_seconds", "hrad_seconds", "links", "elements",
          "peak_memory_bytes", "max_rss_bytes"]
STYLES = ["-", "--", ":", "-."]
PHASE_COLOURS = {"total": "black", "linking": "C0", "refinement": "C1", "visibility": "C2",
                 "solve": "C3", "push_pull": "C4", "clusters": "C5", "shares": "C6"}


def phase_colour(phase, i):
    """A phase's colour: its own, else one of the three the table leaves (matplotlib's
    cycle has ten, so C{5 + i} repeated the first phases' colours from the sixth on)."""
    return PHASE_COLOURS.get(phase, f"C{7 + i % 3}")


# Linux keeps a process's peak resident size across exec, and a child starts with its parent's
# (fork copies the parent's high-water mark; exec keeps the larger): wait4's ru_maxrss of an hrad
# started from this script, and hrad's own stats.peak_memory_bytes (getrusage), would be at least
# this Python's 60 MB with matplotlib loaded. So each run goes through this helper, a fresh
# interpreter of about 5 MB that forks hrad, passes SIGTERM and SIGINT on to it, and writes
# hrad's own rusage (and wall time) to a file: peak sizes exact above that 5 MB floor.
HELPER = r"""
import json, os, signal, sys, time
report, argv = sys.argv[1], sys.argv[2:]
child, pending = None, []
def forward(signum, frame):
    if child is None:
        pending.append(signum)
    else:
        os.kill(child, signum)
signal.signal(signal.SIGTERM, forward)
signal.signal(signal.SIGINT, forward)
start = time.monotonic()
child = os.fork()
if child == 0:
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    try:
        os.execv(argv[0], argv)
    finally:
        os._exit(127)
for signum in pending:
    os.kill(child, signum)
_, status, ru = os.wait4(child, 0)
wall = time.monotonic() - start
code = os.waitstatus_to_exitcode(status)
with open(report + ".tmp", "w") as f:
    json.dump({"returncode": code, "wall_seconds": wall, "user_seconds": ru.ru_utime,
               "system_seconds": ru.ru_stime, "cpu_seconds": ru.ru_utime + ru.ru_stime,
               "max_rss_bytes": ru.ru_maxrss * 1024}, f)
os.replace(report + ".tmp", report)
sys.exit(code if code >= 0 else 128 - code)
"""


def run_isolated(command, stderr_path, timeout):
    """common.run_measured through HELPER: the same fields, measured on hrad itself."""
    report = stderr_path + ".rusage.json"
    if os.path.exists(report):
        os.unlink(report)
    measured = common.run_measured(["/usr/bin/python3", "-S", "-c", HELPER, report] + command,
                                   stderr_path=stderr_path, timeout=timeout)
    measured["max_rss_floor_bytes"] = None
    if os.path.exists(report):
        inner = common.read_json(report)
        os.unlink(report)
        for k in ("wall_seconds", "user_seconds", "system_seconds", "cpu_seconds", "max_rss_bytes"):
            measured[k] = inner[k]
        measured["returncode"] = inner["returncode"]
        measured["max_rss_floor_bytes"] = 5 << 20
    return measured


def parse_list(text, what, convert, kind):
    try:
        values = [convert(v) for v in text.split(",") if v.strip()]
    except ValueError:
        common.fail(f"--{what} {text!r}: give a comma-separated list of {kind}")
    if not values:
        common.fail(f"--{what}: an empty list")
    if len(set(values)) != len(values):
        common.fail(f"--{what} {text!r}: a value is listed twice")
    return values


def positive_int(v):
    n = int(v)
    if n < 1:
        raise ValueError
    return n


def check_clustering(hrad, modes):
    """Every mode but `default` needs an hrad whose options table has --clustering with that
    choice; say so before running anything rather than record a failure a run."""
    wanted = [m for m in modes if m != "default"]
    if not wanted:
        return
    try:
        table = json.loads(subprocess.run([hrad, "options"], check=True, capture_output=True,
                                          text=True).stdout)
    except (OSError, subprocess.CalledProcessError, json.JSONDecodeError) as e:
        common.fail(f"{hrad}: cannot read its options table (hrad options): {e}")
    row = next((r for r in table if r.get("name") == "clustering"), None)
    if row is None:
        common.fail(f"{hrad} has no --clustering option; run with --clustering default "
                    f"(no flag), or build an hrad with clustering")
    choices = row.get("choices")
    for m in wanted:
        if choices and m not in choices:
            common.fail(f"--clustering {m}: {hrad} knows {', '.join(choices)}")


# The scene families: the writer (a study program beside hrad) and the name of its scenes.
#   hall   experiments/scale_scene.h: a hall tiled into quads, boxes on a jittered grid, some
#          stacked or touching (the series' own);
#   dense  experiments/dense_hall.h: one 100 x 100 x 30 m hall whose floor, ceiling and walls
#          are single faces, k x k boxes on the floor (each 60% of its cell, jittered), lamps
#          lying on the ceiling: conditioning cuts the floor along every outline.
FAMILIES = {"hall": "write_scale_scene", "dense": "write_dense_hall"}


def write_scene(writer, folder, faces, seed, family="hall"):
    """The scene nearest `faces` faces: (path, actual faces, boxes, sha256, seconds)."""
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, f"{family}_{faces}_s{seed}.obj")
    measured = common.run_measured([writer, path, str(faces), str(seed)],
                                   stdout_path=path + ".txt", stderr_path=path + ".err")
    with open(path + ".txt") as f:
        said = f.read()
    if measured["returncode"] != 0:
        with open(path + ".err") as f:
            common.fail(f"{writer} {path} {faces} {seed} failed: {f.read().strip()}")
    m = re.search(r": (\d+) faces \((?:(\d+) boxes|k = (\d+))", said)
    if not m:
        common.fail(f"{writer}: cannot read the face count from {said!r}")
    boxes = int(m.group(2)) if m.group(2) else int(m.group(3)) ** 2
    for p in (path + ".txt", path + ".err"):
        os.unlink(p)
    return path, int(m.group(1)), boxes, common.file_sha256(path), measured["wall_seconds"]


def run_id(faces, mode, scene_sha, threads, extra):
    key = json.dumps({"scene_sha256": scene_sha, "mode": mode, "threads": threads,
                      "extra": extra}, sort_keys=True)
    return f"faces{faces}_{mode}_{hashlib.sha1(key.encode()).hexdigest()[:10]}"


def solve_command(hrad, scene, json_path, threads, mode, extra):
    command = [hrad, "solve", scene, "--json", json_path, "--threads", str(threads)]
    if mode != "default":
        command += ["--clustering", mode]
    return command + extra


def summary_of(result):
    """What a row keeps of hrad's JSON."""
    s = result.get("stats", {})
    power = result.get("power", {})
    emitted, escaped = sum(power.get("emitted", [0])), sum(power.get("escaped", [0]))
    return {
        "seconds": s.get("seconds", {}),
        "links": s.get("links"), "elements": s.get("elements"), "leaves": s.get("leaves"),
        "form_factors": s.get("form_factors"), "rays": s.get("rays"),
        "iterations": s.get("iterations"), "converged": s.get("converged"),
        "refinement_rounds": s.get("refinement_rounds"),
        "refinement_stopped_by": s.get("refinement_stopped_by"),
        "peak_memory_bytes": s.get("peak_memory_bytes"),
        "power_imbalance": s.get("power_imbalance"),
        "escaped_fraction": escaped / emitted if emitted > 0 else None,
        "energy_departure": (s.get("energy_balance") or {}).get("departure"),
        "trusted": result.get("trusted"), "untrusted_reasons": result.get("untrusted_reasons"),
        "budget": s.get("budget"), "clustering": s.get("clustering"),
        "warnings": result.get("warnings", []),
    }


def run_one(args, hrad, scene, rid, mode, extra, info):
    folder = os.path.join(args.out, "runs", rid)
    os.makedirs(folder, exist_ok=True)
    json_path = os.path.join(folder, "solve.json")
    stderr_path = os.path.join(folder, "stderr.txt")
    if os.path.exists(json_path):
        os.unlink(json_path)  # a leftover of a run stopped before its run.json
    command = solve_command(hrad, scene, json_path, args.threads, mode, extra)
    started = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    load_start = common.load_average()
    measured = run_isolated(command, stderr_path, args.timeout)
    with open(stderr_path) as f:
        stderr = f.read()
    record = {"id": rid, "command": command, "clustering": mode, "threads": args.threads,
              "extra": extra, "timeout": args.timeout, "measured": measured,
              "load_average": {"start": load_start, "end": common.load_average()},
              "started_utc": started, "stderr": stderr[-4000:], **info}
    if measured["timed_out"]:
        record["status"] = "timeout"
    elif measured["returncode"] == 3 and os.path.exists(json_path):
        # An answer hrad does not trust (diverged, or energy off by more than 5%): kept, and
        # marked as such in the table and the figure.
        record["status"] = "untrusted"
        record["result"] = summary_of(common.read_json(json_path))
    elif measured["returncode"] != 0 or not os.path.exists(json_path):
        record["status"] = "failed"
    else:
        record["status"] = "ok"
        record["result"] = summary_of(common.read_json(json_path))
    common.write_json_atomic(os.path.join(folder, "run.json"), record)
    return record


def describe(r):
    m = r["measured"]
    if r["status"] == "untrusted":
        res = r["result"]
        return (f"untrusted after {m['wall_seconds']:.1f} s, {m['max_rss_bytes'] / 1e6:.0f} MB: "
                + "; ".join(res.get("untrusted_reasons") or []))
    if r["status"] != "ok":
        last = r["stderr"].strip().splitlines()[-1:] or [""]
        return f"{r['status']} after {m['wall_seconds']:.1f} s (status {m['returncode']}): {last[0]}"
    res = r["result"]
    return (f"{m['wall_seconds']:.1f} s wall, {m['cpu_seconds']:.1f} s CPU, "
            f"{m['max_rss_bytes'] / 1e6:.0f} MB, {res.get('links') or 0:,} links, "
            f"{res.get('elements') or 0:,} elements")


def face_radiosity(folder):
    """(areas, radiosities) of a run's faces, from its solve.json."""
    result = common.read_json(os.path.join(folder, "solve.json"))
    return [p["area"] for p in result["patches"]], [p["radiosity"] for p in result["patches"]]


def difference(a, b):
    """Area-weighted L1 difference of the face radiosities of a against b, relative to b."""
    (area, B_a), (_, B_b) = a, b
    if len(B_a) != len(B_b):
        return None
    diff = sum(w * sum(abs(x - y) for x, y in zip(p, q)) for w, p, q in zip(area, B_a, B_b))
    norm = sum(w * sum(abs(y) for y in q) for w, q in zip(area, B_b))
    return diff / norm if norm > 0 else None


def row_of(r):
    m = r["measured"]
    row = {"faces": r["faces"], "faces_target": r["faces_target"], "boxes": r["boxes"],
           "clustering": r["clustering"], "status": r["status"], "returncode": m["returncode"],
           "wall_seconds": m["wall_seconds"], "cpu_seconds": m["cpu_seconds"],
           "max_rss_bytes": m["max_rss_bytes"], "threads": r["threads"],
           "load_average_start": (r["load_average"]["start"] or [None])[0],
           "id": r["id"]}
    res = r.get("result")
    if res:
        seconds = res["seconds"]
        row["hrad_seconds"] = seconds.get("total")
        for k, v in seconds.items():
            if k != "total":
                row[f"{k}_seconds"] = v
        for k in ("links", "elements", "leaves", "form_factors", "rays", "iterations",
                  "converged", "refinement_stopped_by", "peak_memory_bytes", "power_imbalance",
                  "escaped_fraction", "energy_departure", "trusted"):
            row[k] = res.get(k)
        budget = res.get("budget") or {}
        row["budget_stopped_by"] = budget.get("stopped_by")
        row["estimated_memory_bytes"] = budget.get("estimated_memory_bytes")
        row["peak_estimated_memory_bytes"] = budget.get("peak_estimated_memory_bytes")
        row["warnings"] = len(res.get("warnings", []))
    return row


def fit(rows, key):
    """Least squares of log10(key) against log10(faces): {"slope", "intercept", "faces"}."""
    pts = [(r["faces"], r[key]) for r in rows
           if r["status"] == "ok" and isinstance(r.get(key), (int, float)) and r[key] > 0]
    big = [p for p in pts if p[0] >= FIT_FROM]
    used = big if len(big) >= 2 else pts
    if len(used) < 2 or len({f for f, _ in used}) < 2:
        return None
    xs = [math.log10(f) for f, _ in used]
    ys = [math.log10(v) for _, v in used]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return {"slope": slope, "intercept": my - slope * mx, "faces": sorted(f for f, _ in used),
            "over": f">= {FIT_FROM}" if used is big else "all"}


def slope_text(f):
    return f"slope {f['slope']:.2f}" if f else "slope n/a"


def plot(rows, modes, slopes, out, settings):
    # Imported here, so that refusing bad arguments takes no time.
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    fig, axes = plt.subplots(1, 3, figsize=(18, 6))
    style = {m: STYLES[i % len(STYLES)] for i, m in enumerate(modes)}
    ok = {m: sorted((r for r in rows if r["clustering"] == m and r["status"] == "ok"),
                    key=lambda r: r["faces"]) for m in modes}
    bad = [r for r in rows if r["status"] != "ok"]
    phases = [p for p in PHASES if any(f"{p}_seconds" in r for r in rows)]
    phases += sorted({k[:-len("_seconds")] for r in rows for k in r
                      if k.endswith("_seconds") and k[:-len("_seconds")] not in
                      PHASES + ["wall", "cpu", "hrad"]})

    def line(ax, m, key, colour, **kw):
        pts = [(r["faces"], r[key]) for r in ok[m]
               if isinstance(r.get(key), (int, float)) and r[key] > 0]
        if pts:
            ax.plot(*zip(*pts), ls=style[m], color=colour, marker="o", ms=3, **kw)

    def reference(ax, m, key):
        """Slopes 1 and 2 through the smallest finished point of mode m's key."""
        pts = [(r["faces"], r[key]) for r in ok[m]
               if isinstance(r.get(key), (int, float)) and r[key] > 0]
        if not pts:
            return []
        f0, v0 = min(pts)
        f1 = max(r["faces"] for r in rows)
        handles = []
        for k, alpha in ((1, 0.8), (2, 0.4)):
            ax.plot([f0, f1], [v0, v0 * (f1 / f0) ** k], color="grey", ls=":", lw=1, alpha=alpha)
            handles.append(Line2D([], [], color="grey", ls=":", alpha=alpha,
                                  label=f"reference slope {k}"))
        return handles

    # Time: each phase, hrad's total and the wall time measured from outside (it adds the
    # import and writing the JSON).
    ax = axes[0]
    for m in modes:
        line(ax, m, "wall_seconds", "grey", lw=1.5)
        line(ax, m, "hrad_seconds", PHASE_COLOURS["total"])
        for i, p in enumerate(phases):
            line(ax, m, f"{p}_seconds", phase_colour(p, i), lw=1)
    marks = {"failed": ("x", "red"), "timeout": ("x", "black"), "untrusted": ("s", "orange")}
    for r in bad:
        marker, colour = marks.get(r["status"], ("x", "red"))
        ax.plot(r["faces"], r["wall_seconds"], marker, color=colour, ms=9, mew=2,
                fillstyle="none")
    first = modes[0]
    handles = [Line2D([], [], color="grey", lw=1.5, label="wall: import, solve, output"),
               Line2D([], [], color="black", label="hrad total")]
    handles += [Line2D([], [], color=phase_colour(p, i), lw=1, label=p)
                for i, p in enumerate(phases)]
    handles += [Line2D([], [], color="black", ls=style[m],
                       label=f"{m}: wall {slope_text(slopes[m]['wall_seconds'])}") for m in modes]
    if bad:
        handles += [Line2D([], [], color="black", marker="x", ls="", mew=2, label="timed out"),
                    Line2D([], [], color="red", marker="x", ls="", mew=2, label="failed"),
                    Line2D([], [], color="orange", marker="s", ls="", mew=2, fillstyle="none",
                           label="untrusted (exit 3)")]
    handles += reference(ax, first, "wall_seconds")
    ax.legend(handles=handles, fontsize=7, loc="upper left")
    ax.set_ylabel("seconds")
    ax.set_title("time per phase and in all", fontsize=10)

    # Memory: peak resident size measured outside, and hrad's own peak figure.
    ax = axes[1]
    for m in modes:
        line(ax, m, "max_rss_bytes", "C0")
        line(ax, m, "peak_memory_bytes", "C1", lw=1)
    handles = [Line2D([], [], color="C0", label="peak resident size (hrad's rusage)"),
               Line2D([], [], color="C1", lw=1, label="hrad peak_memory_bytes")]
    handles += [Line2D([], [], color="black", ls=style[m],
                       label=f"{m}: RSS {slope_text(slopes[m]['max_rss_bytes'])}") for m in modes]
    handles += reference(ax, first, "max_rss_bytes")
    ax.legend(handles=handles, fontsize=7, loc="upper left")
    ax.set_ylabel("bytes")
    ax.set_title("memory", fontsize=10)

    # Links (and elements, for what the links are between).
    ax = axes[2]
    for m in modes:
        line(ax, m, "links", "C3")
        line(ax, m, "elements", "C2", lw=1)
    handles = [Line2D([], [], color="C3", label="links"),
               Line2D([], [], color="C2", lw=1, label="elements")]
    handles += [Line2D([], [], color="black", ls=style[m],
                       label=f"{m}: links {slope_text(slopes[m]['links'])}") for m in modes]
    handles += reference(ax, first, "links")
    ax.legend(handles=handles, fontsize=7, loc="upper left")
    ax.set_ylabel("count")
    ax.set_title("links and elements", fontsize=10)

    for ax in axes:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("faces")
        ax.grid(True, which="both", alpha=0.3)
    extra = " ".join(settings["extra"])
    fig.suptitle(f"Scale series: hrad solve on the hall with n boxes (experiments/scale_scene.h), "
                 f"--threads {settings['threads']}{' ' + extra if extra else ''}; slopes fitted "
                 f"log-log over faces >= {FIT_FROM} where two or more finished, else over all",
                 fontsize=11)
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, "scale." + ext), dpi=110)
    plt.close(fig)


def write_tables(records, modes, out, settings):
    rows = sorted((row_of(r) for r in records), key=lambda r: (r["faces"], modes.index(r["clustering"])))
    # Each mode's answer against the first mode's at the same size, where both finished.
    by_key = {(r["faces"], r["clustering"]): r for r in records}
    for row in rows:
        ref = by_key.get((row["faces"], modes[0]))
        if row["clustering"] == modes[0] or row["status"] != "ok" or not ref or ref["status"] != "ok":
            continue
        row[f"difference_vs_{modes[0]}"] = difference(
            face_radiosity(os.path.join(out, "runs", row["id"])),
            face_radiosity(os.path.join(out, "runs", ref["id"])))
    slopes = {m: {k: fit([r for r in rows if r["clustering"] == m], k) for k in FITTED}
              for m in modes}
    keys = []
    for row in rows:
        keys += [k for k in row if k not in keys]
    tmp = os.path.join(out, ".scale.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, os.path.join(out, "scale.csv"))
    common.write_json_atomic(os.path.join(out, "scale.json"),
                             {"settings": common.portable(settings), "rows": rows,
                              "slopes": slopes,
                              "fit": f"least squares of log10 y on log10 faces, over faces >= "
                                     f"{FIT_FROM} where at least two finished, else all"})
    plot(rows, modes, slopes, out, settings)
    return rows, slopes


def raise_interrupt(signum, frame):
    common.terminate_children()
    raise KeyboardInterrupt


def main():
    ap = argparse.ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    ap.add_argument("--hrad", required=True, help="the hrad executable (study_write_scale_scene "
                    "is looked for beside it)")
    ap.add_argument("--out", required=True, help="folder for the runs, the numbers and the figure")
    ap.add_argument("--faces", default=",".join(map(str, DEFAULT_FACES)),
                    help="target face counts, comma-separated (default %(default)s)")
    ap.add_argument("--clustering", default="default",
                    help="clustering modes, comma-separated, of " + ", ".join(MODES) +
                    "; default passes no --clustering (default %(default)s)")
    ap.add_argument("--threads", type=int, default=2, help="hrad --threads (default 2)")
    ap.add_argument("--timeout", type=float, default=3600,
                    help="seconds after which a run is stopped and recorded as timed out "
                    "(default %(default)s; 0: none)")
    ap.add_argument("--extra", default="", help="more hrad solve options, one string "
                    "(--extra \"--min-area-abs 0.5\", or --extra=--rays=4)")
    ap.add_argument("--seed", type=int, default=1, help="the scenes' seed (default 1)")
    ap.add_argument("--family", default="hall", choices=sorted(FAMILIES),
                    help="the generated scenes: hall (the series' own, default) or dense "
                         "(experiments/dense_hall.h)")
    ap.add_argument("--retry-failed", action="store_true", help="redo failed and timed-out runs")
    ap.add_argument("--plot-only", action="store_true",
                    help="only the tables and the figure, from the runs already in --out")
    args = ap.parse_args()

    faces = sorted(parse_list(args.faces, "faces", positive_int,
                                "face counts, each a whole number of at least 1"))
    modes = parse_list(args.clustering, "clustering", str.strip, "modes")
    for m in modes:
        if m not in MODES:
            common.fail(f"--clustering {m!r}: not one of {', '.join(MODES)}")
    if args.threads < 0:
        common.fail("--threads: give 0 (all cores) or more")
    if args.timeout < 0:
        common.fail("--timeout: give 0 (none) or more seconds")
    if args.seed < 0:
        common.fail("--seed: give 0 or more")
    args.timeout = args.timeout or None
    try:
        extra = shlex.split(args.extra)
    except ValueError as e:
        common.fail(f"--extra {args.extra!r}: {e}")
    for option in ("--json", "--threads", "--clustering"):
        if option in extra:
            common.fail(f"--extra: {option} is set by the series itself")
    if not os.access(args.hrad, os.X_OK):
        common.fail(f"{args.hrad}: not an executable")
    hrad = os.path.abspath(args.hrad)
    if not args.plot_only:
        check_clustering(hrad, modes)
        writer = common.study_program(hrad, None, FAMILIES[args.family])
    os.makedirs(os.path.join(args.out, "runs"), exist_ok=True)
    settings = {"hrad": {"path": hrad, "sha256": common.file_sha256(hrad)},
                "git": common.git_revision(), "faces": faces, "clustering": modes,
                "threads": args.threads, "timeout": args.timeout, "extra": extra,
                "seed": args.seed, "family": args.family, "command": sys.argv}
    signal.signal(signal.SIGTERM, raise_interrupt)
    signal.signal(signal.SIGINT, raise_interrupt)

    records = []
    if args.plot_only:
        for name in sorted(os.listdir(os.path.join(args.out, "runs"))):
            path = os.path.join(args.out, "runs", name, "run.json")
            if os.path.exists(path):
                r = common.read_json(path)
                if r["faces_target"] in faces and r["clustering"] in modes:
                    records.append(r)
    else:
        plan, finished = [], 0
        for n in faces:
            path, actual, boxes, sha, seconds = write_scene(
                writer, os.path.join(args.out, "scenes"), n, args.seed, args.family)
            info = {"faces": actual, "faces_target": n, "boxes": boxes, "seed": args.seed,
                    "scene": {"path": os.path.abspath(path), "sha256": sha,
                              "write_seconds": seconds},
                    "hrad": settings["hrad"], "git": settings["git"]}
            for m in modes:
                rid = run_id(n, m, sha, args.threads, extra)
                done = os.path.join(args.out, "runs", rid, "run.json")
                if os.path.exists(done):
                    r = common.read_json(done)
                    if r["status"] == "ok" or not args.retry_failed:
                        records.append(r)
                        finished += 1
                        continue
                plan.append((rid, path, m, info))
        print(f"scale series {args.out}: {len(faces)} sizes x {len(modes)} modes, {finished} "
              f"already finished, {len(plan)} to run", flush=True)
        try:
            for k, (rid, path, m, info) in enumerate(plan):
                print(f"  [{k + 1}/{len(plan)}] {info['faces']} faces, {m}: ", end="", flush=True)
                r = run_one(args, hrad, path, rid, m, extra, info)
                records.append(r)
                print(describe(r), flush=True)
        except KeyboardInterrupt:
            print(f"\nscale series {args.out}: interrupted; the run in flight left no run.json; "
                  "run the same command again to resume", flush=True)
            sys.exit(130)
    rows, slopes = write_tables(records, modes, args.out, settings)
    for m in modes:
        print(f"{m}: " + ", ".join(f"{k} {slope_text(slopes[m][k])}"
                                   for k in ("wall_seconds", "links", "max_rss_bytes")))
    failed = sum(r["status"] == "failed" for r in rows)
    if failed:
        print(f"scale series {args.out}: {failed} run(s) failed; see runs/*/run.json "
              "(timed-out runs are recorded, not failures)", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
