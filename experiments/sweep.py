#!/usr/bin/python3
"""Runs a grid of hrad solves on one scene and keeps one manifest per run.

    sweep.py --hrad build/hrad --spec experiments/grids/cornell.json --out RUN_DIR
    sweep.py --hrad build/hrad --scene cornell --reference ref.json --out RUN_DIR \\
        --grid '{"method": "flat", "flat-subdiv": [2, 4, 8]}' \\
        --grid '{"method": "hierarchical", "oracle": ["f", "bf"], "eps": [0.1, 0.01]}'

A grid is a list of groups; a group maps option names to one value or a list of values, and
stands for every combination of them (the cartesian product); the sweep runs the union of
its groups. A spec file is JSON: {"scene" (a built-in name, or a file: relative to the
repository root, else to the current folder), "reference" (a path, relative to the spec file),
"import": [import options of the scene file, e.g. "--one-sided"], "base": {options of every
group}, "grid": [groups]}; command-line --scene, --reference and --grid take its place. Option names are hrad solve's, without the dashes, as its table lists them (`hrad options`;
every option but threads, which the sweep sets, and dump-links), for instance:

    method (flat | hierarchical), solver, rays, seed, tol, max-iterations, no-visibility
    flat only:         flat-subdiv, ff-tol, flat-quadrature, per-emitter
    hierarchical only: oracle, eps, min-area, min-area-abs, quadrature, max-refinements, budgets

An unknown name, or a name the group's method does not use, is an error (it would make
runs that differ in name only).

Each run is hrad solve ... --threads T --json runs/ID/solve.json [--reference FILE], in
RUN_DIR/runs/ID/ with ID readable from the configuration plus a hash of it (and of the
scene and the reference file's content). When it ends, manifest.json is written atomically
beside it: the command, the git revision, the hrad binary's hash, the configuration, every
stat and every error figure hrad reported, the run's measured wall and CPU seconds and peak
resident memory, and the load average. A run is finished if and only if its manifest
exists, so an interrupted sweep run again resumes where it stopped; failed runs (status
"failed" or "timeout" in their manifest) are redone only with --retry-failed. A run that hrad
answered but did not trust (exit status 3: diverged, or energy off by more than 5%) has status
"untrusted", its stats, errors and "untrusted_reasons" kept; plot.py marks it. With
--backend slurm each run is one task of a Slurm job array (sbatch --wait), writing its manifest
as a local run does, at most --jobs at a time; resuming and failures work the same. With
--reuse OTHER_RUN_DIR, a run already finished there under the same ID is copied.
"""

import argparse
import concurrent.futures
import datetime
import hashlib
import itertools
import shutil
import json
import os
import shlex
import signal
import sys
import threading

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

# The options a grid may name: the rows of the library's options table (`hrad options`), but
# for the ones the sweep sets itself (threads) and outputs (dump-links). Filled by load_options.
COMMON_KEYS, METHOD_KEYS, BOOLEAN_KEYS = set(), {"flat": set(), "hierarchical": set()}, set()
SWEEP_OWNED = {"threads", "dump-links"}


def load_options(hrad):
    """The option names of `hrad options`, by the methods each applies to."""
    import subprocess
    try:
        table = json.loads(subprocess.run([hrad, "options"], check=True, capture_output=True,
                                          text=True).stdout)
    except (OSError, subprocess.CalledProcessError, json.JSONDecodeError) as e:
        common.fail(f"{hrad}: cannot read its options table (hrad options): {e}")
    for row in table:
        if row["name"] in SWEEP_OWNED:
            continue
        if len(row["methods"]) == len(METHOD_KEYS):
            COMMON_KEYS.add(row["name"])
        else:
            for m in row["methods"]:
                METHOD_KEYS[m].add(row["name"])
        if row["type"] == "flag":
            BOOLEAN_KEYS.add(row["name"])


def expand_group(group, where):
    """The configurations of one group: every combination of its listed values."""
    if not isinstance(group, dict):
        common.fail(f"{where}: a group is a JSON object of option: value or [values]")
    keys = sorted(group)
    lists = [group[k] if isinstance(group[k], list) else [group[k]] for k in keys]
    for k, values in zip(keys, lists):
        if not values:
            common.fail(f"{where}: option {k!r} has an empty list of values")
    configs = []
    for combination in itertools.product(*lists):
        config = dict(zip(keys, combination))
        method = config.get("method")
        if method not in METHOD_KEYS:
            common.fail(f"{where}: \"method\" must be \"flat\" or \"hierarchical\", not {method!r}")
        allowed = COMMON_KEYS | METHOD_KEYS[method]
        for k, v in config.items():
            if k not in COMMON_KEYS | METHOD_KEYS["flat"] | METHOD_KEYS["hierarchical"]:
                common.fail(f"{where}: unknown option {k!r}; known: "
                            f"{', '.join(sorted(COMMON_KEYS | set().union(*METHOD_KEYS.values())))}")
            if k not in allowed:
                common.fail(f"{where}: option {k!r} does not apply to method {method!r}")
            if k in BOOLEAN_KEYS and not isinstance(v, bool):
                common.fail(f"{where}: option {k!r} takes true or false")
            if k not in BOOLEAN_KEYS and (isinstance(v, bool) or not isinstance(v, (int, float, str))):
                common.fail(f"{where}: option {k!r}: {v!r} is not a number or a name")
        configs.append(config)
    return configs


IMPORT_OPTIONS = {"--one-sided", "--two-sided", "--keep-duplicates"}  # and --tessellation N


def check_import_options(options, where):
    """The spec's "import": hrad's import options of a scene file, as a list of arguments."""
    if not isinstance(options, list) or not all(isinstance(o, str) for o in options):
        common.fail(f"{where}: \"import\" is a list of hrad import options, e.g. [\"--one-sided\"]")
    i = 0
    while i < len(options):
        if options[i] == "--tessellation" and i + 1 < len(options) and options[i + 1].isdigit():
            i += 2
        elif options[i] in IMPORT_OPTIONS:
            i += 1
        else:
            common.fail(f"{where}: \"import\": {options[i]!r} is not an import option; known: "
                        f"{', '.join(sorted(IMPORT_OPTIONS))}, --tessellation N")
    return options


def solve_command(hrad, scene, config, threads, json_path, reference, import_options=()):
    command = [hrad, "solve", scene] + list(import_options)
    for k in sorted(config):
        v = config[k]
        if k in BOOLEAN_KEYS:
            if v:
                command.append(f"--{k}")
        else:
            command += [f"--{k}", repr(v) if isinstance(v, float) else str(v)]
    command += ["--threads", str(threads), "--json", json_path]
    if reference:
        command += ["--reference", reference]
    return command


def run_id(scene, config, threads, reference_sha, import_options=()):
    """Readable (method and values) and unique (a hash of everything that changes the
    answer or its cost; the import options only when there are any, so that the IDs of
    sweeps without them stay what they were)."""
    key = {"scene": scene, "config": config, "threads": threads, "reference_sha256": reference_sha}
    if import_options:
        key["import"] = list(import_options)
    key = json.dumps(key, sort_keys=True)
    digest = hashlib.sha1(key.encode()).hexdigest()[:10]
    parts = [config["method"]] + [f"{k}-{config[k]}" for k in sorted(config) if k != "method"]
    slug = "_".join(parts).replace("/", "-").replace(" ", "")
    return f"{slug[:100]}_{digest}"


class Sweep:
    def __init__(self, args, scene, reference, configs, import_options=()):
        self.args = args
        self.scene = scene
        self.import_options = list(import_options)
        self.reference = os.path.abspath(reference) if reference else None
        self.configs = configs
        self.hrad = os.path.abspath(args.hrad)
        self.hrad_sha = common.file_sha256(self.hrad)
        self.reference_sha = common.file_sha256(self.reference) if self.reference else None
        self.reference_info = None
        if self.reference:
            ref = common.read_json(self.reference)
            self.reference_info = {"file": self.reference, "sha256": self.reference_sha,
                                   "kind": ref.get("kind"), "settings": ref.get("settings"),
                                   "cost": ref.get("cost")}
        self.git = common.git_revision()
        self.interrupted = threading.Event()
        self.lock = threading.Lock()
        self.done = 0

    def log(self, text):
        with self.lock:
            print(text, flush=True)

    def run_one(self, index, config):
        rid = run_id(self.scene, config, self.args.threads, self.reference_sha, self.import_options)
        folder = os.path.join(self.args.out, "runs", rid)
        manifest_path = os.path.join(folder, "manifest.json")
        os.makedirs(folder, exist_ok=True)
        json_path = os.path.join(folder, "solve.json")
        stderr_path = os.path.join(folder, "stderr.txt")
        command = solve_command(self.hrad, self.scene, config, self.args.threads, json_path,
                                self.reference, self.import_options)
        started = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
        load_start = common.load_average()
        if os.path.exists(json_path):
            os.unlink(json_path)  # a leftover of an interrupted run
        measured = common.run_measured(command, stderr_path=stderr_path, timeout=self.args.timeout)
        if self.interrupted.is_set():
            return rid, None  # killed by our own interrupt: not finished, redo on resume
        with open(stderr_path) as f:
            stderr = f.read()
        manifest = {
            "id": rid, "command": command, "cwd": os.getcwd(), "git": self.git,
            "hrad": {"path": self.hrad, "sha256": self.hrad_sha}, "scene": self.scene,
            "import_options": self.import_options, "config": config,
            "threads": self.args.threads, "reference": self.reference_info,
            "measured": measured, "load_average": {"start": load_start, "end": common.load_average()},
            "started_utc": started, "stderr": stderr[-4000:],
        }
        if measured["timed_out"]:
            manifest["status"] = "timeout"
        elif measured["returncode"] not in (0, 3) or not os.path.exists(json_path):
            manifest["status"] = "failed"
        else:
            # Status 3: hrad wrote the answer but does not trust it (diverged, or energy off by
            # more than 5%): kept, with its reasons, and marked on the plots.
            result = common.read_json(json_path)
            manifest["status"] = "ok" if measured["returncode"] == 0 else "untrusted"
            manifest["untrusted_reasons"] = result.get("untrusted_reasons", [])
            for key in ("stats", "error", "power", "warnings", "method", "scene_hash"):
                if key in result:
                    manifest[key] = result[key]
        common.write_json_atomic(manifest_path, manifest)
        return rid, manifest

    def describe(self, manifest):
        if manifest["status"] not in ("ok", "untrusted"):
            last = manifest["stderr"].strip().splitlines()[-1:] or [""]
            return f"{manifest['status']} (status {manifest['measured']['returncode']}): {last[0]}"
        s = manifest["stats"]
        text = f"{s['seconds']['total']:.2f} s, cpu {manifest['measured']['cpu_seconds']:.2f} s"
        e = common.lookup(manifest, "error.reflected.L1.luminance")
        if e is not None:
            text += f", L1(B-E) {e:.4f}, L1(B) {common.lookup(manifest, 'error.L1.luminance'):.4f}"
        if manifest["status"] == "untrusted":
            text += "; untrusted: " + "; ".join(manifest["untrusted_reasons"])
        return text

    def run(self):
        todo = []
        skipped = reused = 0
        for i, config in enumerate(self.configs):
            rid = run_id(self.scene, config, self.args.threads, self.reference_sha, self.import_options)
            path = os.path.join(self.args.out, "runs", rid, "manifest.json")
            for other in self.args.reuse:
                source = os.path.join(other, "runs", rid)
                if not os.path.exists(path) and os.path.exists(os.path.join(source, "manifest.json")):
                    if common.read_json(os.path.join(source, "manifest.json")).get("status") == "ok":
                        shutil.rmtree(os.path.join(self.args.out, "runs", rid), ignore_errors=True)
                        shutil.copytree(source, os.path.join(self.args.out, "runs", rid))
                        reused += 1
            if os.path.exists(path):
                m = common.read_json(path)
                if m.get("status") == "ok" or not self.args.retry_failed:
                    skipped += 1
                    continue
            todo.append((i, config))
        self.log(f"sweep {self.args.out}: {len(self.configs)} runs, {skipped} already finished, "
                 f"{len(todo)} to run in {self.args.jobs} jobs of {self.args.threads} thread(s)"
                 + (f" ({reused} finished runs copied from --reuse)" if reused else ""))
        if self.args.backend == "slurm":
            return self.run_slurm(todo)
        failures = 0
        pool = concurrent.futures.ThreadPoolExecutor(max_workers=self.args.jobs)
        try:
            futures = {pool.submit(self.run_one, i, c): c for i, c in todo}
            for future in concurrent.futures.as_completed(futures):
                rid, manifest = future.result()
                if manifest is None:
                    continue
                self.done += 1
                failures += manifest["status"] == "failed"
                self.log(f"  [{self.done}/{len(todo)}] {rid}: {self.describe(manifest)}")
        except KeyboardInterrupt:
            self.interrupted.set()
            common.terminate_children()
            pool.shutdown(wait=True, cancel_futures=True)
            self.log(f"sweep {self.args.out}: interrupted; {self.done} runs finished this time; "
                     "run the same command again to resume")
            sys.exit(130)
        pool.shutdown(wait=True)
        return failures


    def run_slurm(self, todo):
        """One job-array task per run, each running run_one (so each writes its manifest as a
        local run does); sbatch --wait returns when every task has ended. A task that ended
        without a manifest (killed, node lost) counts as failed and is redone on resume."""
        if not todo:
            return 0
        import subprocess
        folder = os.path.join(os.path.abspath(self.args.out), "slurm")
        os.makedirs(folder, exist_ok=True)
        tasks = os.path.join(folder, "tasks.json")
        common.write_json_atomic(tasks, [c for _, c in todo])
        argv = [a for a in sys.argv[1:]]
        task = [sys.executable, os.path.abspath(__file__)] + argv + ["--slurm-task", tasks]
        command = ["sbatch", "--parsable", "--wait", f"--array=0-{len(todo) - 1}%{self.args.jobs}",
                   f"--cpus-per-task={self.args.threads}", "--job-name=hrad-sweep",
                   f"--output={folder}/task_%a.out", f"--chdir={os.getcwd()}"]
        if self.args.partition:
            command.append(f"--partition={self.args.partition}")
        command += ["--wrap", " ".join(shlex.quote(a) for a in task)]
        self.log(f"sweep {self.args.out}: submitting {len(todo)} array tasks to Slurm")
        proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            stdout, stderr = proc.communicate()
        except KeyboardInterrupt:
            job = proc.stdout.readline().strip() if proc.stdout else ""
            if job:
                subprocess.run(["scancel", job.split(";")[0]], check=False)
            proc.kill()
            self.log(f"sweep {self.args.out}: interrupted; run the same command again to resume")
            sys.exit(130)
        job = stdout.strip().splitlines()[0].split(";")[0] if stdout.strip() else "?"
        if proc.returncode != 0 and not stdout.strip():
            common.fail(f"sbatch failed (status {proc.returncode}): {stderr.strip()}")
        failures = 0
        for k, (_, config) in enumerate(todo):
            rid = run_id(self.scene, config, self.args.threads, self.reference_sha, self.import_options)
            path = os.path.join(self.args.out, "runs", rid, "manifest.json")
            if not os.path.exists(path):
                failures += 1
                self.log(f"  [{k + 1}/{len(todo)}] {rid}: failed: Slurm task {job}_{k} ended "
                         f"without a manifest; see {folder}/task_{k}.out")
                continue
            manifest = common.read_json(path)
            failures += manifest["status"] == "failed"
            self.log(f"  [{k + 1}/{len(todo)}] {rid}: {self.describe(manifest)}")
        return failures


def raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                     epilog="See the top of this file for the grid format.")
    parser.add_argument("--hrad", required=True, help="the hrad executable")
    parser.add_argument("--out", required=True, help="the run folder (made if missing)")
    parser.add_argument("--spec", help="a JSON grid spec file")
    parser.add_argument("--scene", help="OBJ file or built-in name (overrides the spec's)")
    parser.add_argument("--reference", help="reference file for the error (overrides the spec's)")
    parser.add_argument("--grid", action="append", default=[],
                        help="a group as inline JSON (repeatable; replaces the spec's grid)")
    parser.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    parser.add_argument("--threads", type=int, default=1, help="hrad --threads per run (default 1)")
    parser.add_argument("--timeout", type=float, help="seconds after which a run is stopped")
    parser.add_argument("--reuse", action="append", default=[],
                        help="another run folder: its finished runs of the same ID (same scene, "
                             "configuration, threads and reference) are copied, not redone")
    parser.add_argument("--retry-failed", action="store_true", help="redo failed and timed-out runs")
    parser.add_argument("--backend", choices=["local", "slurm"], default="local",
                        help="local (default): --jobs runs at a time on this machine; slurm: one "
                             "job-array task per run (sbatch), at most --jobs at a time")
    parser.add_argument("--partition", help="slurm: the partition (default: the cluster's)")
    parser.add_argument("--slurm-task", help=argparse.SUPPRESS)  # internal: one array task
    args = parser.parse_args()
    if args.jobs < 1 or args.threads < 1:
        common.fail("--jobs and --threads must be at least 1")
    if not os.access(args.hrad, os.X_OK):
        common.fail(f"{args.hrad}: not an executable")
    load_options(args.hrad)

    spec = {}
    spec_dir = os.getcwd()
    if args.spec:
        try:
            spec = common.read_json(args.spec)
        except (OSError, json.JSONDecodeError) as e:
            common.fail(f"{args.spec}: {e}")
        spec_dir = os.path.dirname(os.path.abspath(args.spec))
        unknown = set(spec) - {"scene", "reference", "import", "base", "grid", "comment"}
        if unknown:
            common.fail(f"{args.spec}: unknown keys {sorted(unknown)}; known: scene, reference, "
                        "import, base, grid, comment")
    import_options = check_import_options(spec.get("import", []), args.spec)
    scene = args.scene or spec.get("scene")
    if not scene:
        common.fail("no scene: give --scene or \"scene\" in the spec")
    in_repo = os.path.join(common.REPO, scene)
    if not args.scene and not os.path.isabs(scene) and os.path.exists(in_repo):
        scene = in_repo  # a spec's scene file is relative to the repository root
    if os.path.exists(scene):
        scene = os.path.abspath(scene)
    reference = args.reference
    if not reference and spec.get("reference"):
        reference = os.path.join(spec_dir, spec["reference"])
    if reference and not os.path.exists(reference):
        common.fail(f"{reference}: no such reference file")
    groups = []
    for i, text in enumerate(args.grid):
        try:
            groups.append((json.loads(text), f"--grid #{i + 1}"))
        except json.JSONDecodeError as e:
            common.fail(f"--grid #{i + 1}: not JSON: {e}")
    if not groups:
        groups = [(g, f"{args.spec}: grid[{i}]") for i, g in enumerate(spec.get("grid", []))]
    if not groups:
        common.fail("an empty grid: give --grid or a spec with \"grid\"")
    base = spec.get("base", {})
    configs = []
    seen = set()
    for group, where in groups:
        for config in expand_group({**base, **group}, where):
            key = json.dumps(config, sort_keys=True)
            if key not in seen:
                seen.add(key)
                configs.append(config)

    os.makedirs(os.path.join(args.out, "runs"), exist_ok=True)
    sweep = Sweep(args, scene, reference, configs, import_options)
    if args.slurm_task:
        # One array task: its run of the list the submitting sweep wrote, with a manifest.
        todo = common.read_json(args.slurm_task)
        config = todo[int(os.environ["SLURM_ARRAY_TASK_ID"])]
        rid, manifest = sweep.run_one(0, config)
        print(f"{rid}: {sweep.describe(manifest)}")
        sys.exit(0)
    common.write_json_atomic(os.path.join(args.out, "sweep.json"), {
        "scene": scene, "import_options": import_options, "reference": sweep.reference_info,
        "groups": [g for g, _ in groups],
        "base": base, "jobs": args.jobs, "threads": args.threads,
        "hrad": {"path": sweep.hrad, "sha256": sweep.hrad_sha}, "git": sweep.git,
        "runs": [run_id(scene, c, args.threads, sweep.reference_sha, import_options)
                 for c in configs]})
    # SIGTERM ends a sweep as Ctrl-C does: children stopped, no manifest for them.
    signal.signal(signal.SIGTERM, raise_interrupt)
    failures = sweep.run()
    if failures:
        print(f"sweep {args.out}: {failures} run(s) failed; see their manifest.json "
              "(timed-out runs are recorded, not failures)", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
