"""The Python module `hrad` (python/module.cpp), run by ctest with PYTHONPATH=build/python and
HRAD_BINARY set: every function, errors as ValueError naming the option or file:line, and the
same answer from the module and the command line, bit for bit."""
import json
import logging
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import hrad

HRAD = os.environ["HRAD_BINARY"]
SOURCE = os.environ["HRAD_SOURCE_DIR"]
TIMING_KEYS = {"seconds", "peak_memory_bytes"}


def strip_timings(d):
    if isinstance(d, dict):
        return {k: strip_timings(v) for k, v in d.items() if k not in TIMING_KEYS}
    if isinstance(d, list):
        return [strip_timings(x) for x in d]
    return d


def cli_json(tmp_path, *args):
    out = tmp_path / "cli.json"
    subprocess.run([HRAD, "solve", *args, "--json", str(out)], check=True,
                   stderr=subprocess.DEVNULL)
    return json.loads(out.read_text())


@pytest.fixture(scope="module")
def cornell():
    return hrad.load("cornell")


@pytest.fixture(scope="module")
def solved(cornell):
    return hrad.solve(cornell, max_links=30000)


def test_load_builtin_and_obj(cornell):
    assert cornell.faces == 20
    from_file = hrad.load(os.path.join(SOURCE, "scenes", "cornell_box.obj"))
    assert from_file.hash == cornell.hash  # the built-in is the shipped file
    assert hrad.load("furnace:0.9").faces == 6


def test_load_conditions_unless_told_not_to(tmp_path, cornell):
    # As `hrad solve`: the Cornell Box's floor is cut along the blocks and the parts under them
    # left out; conform=False is `--no-conform`.
    uncut = hrad.load("cornell", conform=False)
    assert uncut.conform is None and uncut.patches == 20
    c = cornell.conform
    assert c["patches_before"] == 20 and c["patches_after"] == cornell.patches > 20
    # Left out: exactly the blocks' footprints, 27,633 + 27,626.5 mm^2 from the Cornell data's
    # top faces (in as many pieces as the cut order makes).
    assert c["pieces_dropped"] >= 2 and c["faces_dropped"] == 0
    assert abs(c["area_dropped"] - 55259.5) <= 1e-9 * 55259.5
    assert cornell.hash != uncut.hash
    r = hrad.solve(cornell, max_links=30000)
    assert r.stats.conform == c
    cli = cli_json(tmp_path, "cornell", "--max-links", "30000")
    assert cli["scene_hash"] == cornell.hash and cli["stats"]["conform"]["segments"] == c["segments"]
    assert hrad.solve(uncut, max_links=30000).stats.conform is None


def test_load_takes_the_cli_import_options(tmp_path):
    # two_sided, one_sided, keep_duplicates and tessellation are --two-sided, --one-sided,
    # --keep-duplicates and --tessellation: the same scene, hash for hash.
    box = os.path.join(SOURCE, "scenes", "cornell_box.obj")
    two = hrad.load(box, two_sided=True)
    assert two.faces == 40 and two.hash == cli_hash_of(tmp_path, box, "--two-sided")
    assert two.hash != hrad.load(box).hash
    with pytest.raises(hrad.InputError, match="contradict"):
        hrad.load(box, two_sided=True, one_sided=True)
    disc = _mgf_disc(tmp_path)
    with pytest.raises(hrad.InputError, match="tessellation"):
        hrad.load(str(disc), tessellation=2)
    eight = hrad.load(str(disc), tessellation=8)
    assert eight.hash == cli_hash_of(tmp_path, disc, "--tessellation", "8")
    assert eight.hash != hrad.load(str(disc)).hash


def _mgf_disc(tmp_path):
    # A lit disc over a square: MGF's ring primitive, which --tessellation divides.
    path = tmp_path / "disc.mgf"
    path.write_text("m lamp =\n\ted 100\nv c =\n\tp 0 0 1\n\tn 0 0 -1\nring c 0 0.2\n"
                    "m grey =\n\tc\n\trd 0.5\nv a =\n\tp -1 -1 0\nv b =\n\tp 1 -1 0\n"
                    "v d =\n\tp 1 1 0\nv e =\n\tp -1 1 0\nf a b d e\n")
    return path


def cli_hash_of(tmp_path, scene, *flags):
    out = tmp_path / "info.json"
    subprocess.run([HRAD, "info", str(scene), *flags, "--json", str(out)], check=True,
                   capture_output=True)
    return json.loads(out.read_text())["scene_hash"]


def test_bad_scene_is_a_value_error_with_the_cli_text(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n")
    with pytest.raises(ValueError) as e:
        hrad.load(str(bad))
    assert f"{bad}:4:" in str(e.value)
    assert isinstance(e.value, hrad.InputError)
    cli = subprocess.run([HRAD, "solve", str(bad)], capture_output=True, text=True)
    assert cli.returncode == 2
    assert f"hrad: error: {e.value}" in cli.stderr


@pytest.mark.parametrize("args", [[], ["--method", "flat"], ["--solver", "shoot", "--oracle", "f"]])
def test_module_and_cli_agree_bit_for_bit(tmp_path, cornell, args):
    kwargs = {}
    for k in range(0, len(args), 2):
        kwargs[args[k][2:].replace("-", "_")] = args[k + 1]
    r = hrad.solve(cornell, **kwargs)
    assert strip_timings(r.to_json()) == strip_timings(cli_json(tmp_path, "cornell", *args))
    cli = cli_json(tmp_path, "cornell", *args)
    B = np.array([p["radiosity"] for p in cli["patches"]])
    assert np.array_equal(r.patches.B, B)


def test_thread_count_does_not_change_the_answer(cornell):
    one = hrad.solve(cornell, threads=1, max_links=20000)
    two = hrad.solve(cornell, threads=2, max_links=20000)
    assert np.array_equal(one.patches.B, two.patches.B)
    assert np.array_equal(one.links.F, two.links.F)


def wrong_cases():
    """(kwargs, the name the error must carry) for every option: wrong method, out of range,
    wrong type."""
    for row in hrad.options():
        name = row["name"].replace("-", "_")
        typ = row["type"]
        good = {"integer": 1, "real": 0.5, "text": "x", "flag": True}[typ]
        if "min" in row and typ == "integer":
            good = int(row["min"]) + 1
        if "choices" in row:
            good = row["choices"][0]
        if len(row["methods"]) == 1:
            other = "hierarchical" if row["methods"][0] == "flat" else "flat"
            yield {"method": other, name: good}, name
        if "min" in row:
            lo = row["min"]
            yield {name: (int(lo) - 1 if typ == "integer" else (lo / 2 if lo > 0 else -1.0))}, name
            if row["max"] is not None:
                yield {name: (int(row["max"]) + 1 if typ == "integer" else row["max"] * 2)}, name
        if "choices" in row:
            yield {name: "no-such-value"}, name
        yield {name: [1] if typ != "text" else 3}, name
        if typ == "integer":
            yield {name: 1.5}, name
        if typ == "real" or typ == "integer":
            yield {name: "1"}, name


def test_every_option_refused_with_an_error_naming_it(cornell):
    cases = list(wrong_cases())
    assert len(cases) > 60
    for kwargs, name in cases:
        with pytest.raises(ValueError) as e:
            hrad.solve(cornell, **kwargs)
        assert str(e.value).startswith(name + ":"), (kwargs, str(e.value))


def test_unknown_option(cornell):
    with pytest.raises(ValueError, match="no_such_option: unknown option"):
        hrad.solve(cornell, no_such_option=1)


def test_arrays_describe_the_hierarchy(solved):
    r = solved
    n_links = r.stats.links
    assert r.links.receiver.shape == r.links.source.shape == r.links.F.shape == (n_links,)
    assert r.links.V.shape == (n_links,)
    n_el = r.stats.elements
    assert r.tree.parent.shape == (n_el,)
    assert r.links.receiver.max() < n_el and r.links.source.max() < n_el
    assert np.all((r.links.V >= 0) & (r.links.V <= 1))
    assert np.all(r.links.F >= 0) and np.all(r.links.F <= r.links.V + 1e-6)
    # Clusters first (the root cluster has no parent), then the patches' quadtrees, whose roots
    # hang from clusters.
    clusters = r.tree.is_cluster
    assert r.tree.clusters == clusters.sum() > 0 and np.all(clusters[: r.tree.clusters])
    assert r.tree.parent[0] == -1 and np.all(r.tree.patch[clusters] == -1)
    children = r.tree.cluster_children.reshape(-1, 2)
    assert np.all(r.tree.parent[children] == np.arange(r.tree.clusters)[:, None])
    np.testing.assert_allclose(r.tree.area[: r.tree.clusters],
                               r.tree.area[children].sum(1), rtol=1e-12)
    roots = (r.tree.level == 0) & ~clusters
    assert np.all(clusters[r.tree.parent[roots]])
    assert np.all(r.tree.level[~roots & ~clusters] ==
                  r.tree.level[r.tree.parent[~roots & ~clusters]] + 1)
    leaves = (r.tree.first_child == -1) & ~clusters
    assert leaves.sum() == r.stats.leaves == len(r.leaves.B)
    # The leaves tile every face: their area-weighted B is the face's B.
    area = np.array([_area(p, n) for p, n in zip(r.leaves.polygon, r.leaves.vertices)])
    for f in range(len(r.patches.B)):
        on = r.leaves.face == f
        avg = (area[on, None] * r.leaves.B[on]).sum(0) / area[on].sum()
        np.testing.assert_allclose(avg, r.patches.B[f], rtol=1e-9)
    np.testing.assert_allclose(area.sum(), r.patches.area.sum(), rtol=1e-9)


def _area(poly, n):
    p = poly[:n]
    return 0.5 * np.linalg.norm(sum(np.cross(p[i], p[(i + 1) % n]) for i in range(n)))


def test_stats_are_typed_and_to_dict(solved):
    d = solved.stats.to_dict()
    assert d["links"] == solved.stats.links == len(solved.links.F)
    assert d["refinement_stopped_by"] == "max_links"
    assert "links" in dir(solved.stats)
    with pytest.raises(AttributeError):
        solved.stats.no_such_stat
    p = solved.power
    assert set(p) == {"emitted", "absorbed", "escaped"}


# The two JSON keys whose typed attribute has another name (solvers/stats.h).
JSON_KEY_ATTRIBUTE = {"hierarchical": {"ff_point_evaluations": "kernel_evaluations"},
                      "flat": {"warning": "warnings"}}


@pytest.mark.parametrize("kwargs", [{"max_links": 30000},
                                    {"method": "flat", "solver": "southwell"},
                                    {"method": "flat", "solver": "jacobi", "max_iterations": 2}])
def test_typed_stats_to_dict_is_the_cli_stats(tmp_path, cornell, kwargs):
    args = [x for k, v in kwargs.items() for x in ("--" + k.replace("_", "-"), str(v))]
    r = hrad.solve(cornell, **kwargs)
    st = r.stats
    assert type(st).__name__ == {"flat": "FlatStats", "hierarchical": "HierarchicalStats"}[r.method]
    d = st.to_dict()
    assert strip_timings(d) == strip_timings(cli_json(tmp_path, "cornell", *args)["stats"])
    assert set(d["seconds"]) == set(st.seconds) and "total" in st.seconds
    assert d["peak_memory_bytes"] == st.peak_memory_bytes > 0
    # Every key is an attribute, with the same value where it is a plain one.
    renamed = JSON_KEY_ATTRIBUTE[r.method]
    for key, value in d.items():
        attr = getattr(st, renamed.get(key, key))
        if key in ("budget", "leaf_factor_sums", "leaf_shares", "energy_balance", "factor_sum_check"):
            assert attr.to_dict() == value
        elif key == "warning":
            assert attr == [value]
        else:
            assert attr == value, key
    if r.method == "hierarchical":
        assert st.budget.max_links == 30000 and st.refinement_stopped_by == "max_links"
        assert st.leaf_factor_sums.gather.min <= st.leaf_factor_sums.gather.area_mean
        assert st.leaf_factor_sums.shoot.max == d["leaf_factor_sums"]["shoot"]["max"]
        assert len(st.residual_history) == st.iterations
    elif st.solver == "southwell":
        assert st.shots > 0 and st.converged and st.warnings == []
    else:
        assert st.shots is None and not st.converged and len(st.warnings) == 1
    with pytest.raises(AttributeError):
        st.links = 0  # read-only


def test_flat_result_has_no_links(cornell):
    r = hrad.solve(cornell, method="flat", flat_subdiv=2)
    assert r.method == "flat" and r.links is None and r.tree is None
    assert r.leaves.B.shape == (r.stats.elements, 3)
    # n x n a patch as given; the pieces conditioning cut out of the floor share its 2 x 2
    # (elements of the input patch's size), so the conditioned box has fewer than n x n each.
    uncut = hrad.load("cornell", conform=False)
    assert hrad.solve(uncut, method="flat", flat_subdiv=2).leaves.B.shape == (uncut.patches * 4, 3)
    assert r.stats.elements < cornell.patches * 4


def test_progress_goes_to_the_callback_or_the_logger(cornell, caplog):
    messages = []
    hrad.solve(cornell, max_refinements=1, progress=messages.append)
    assert messages and messages[0].startswith("refinement round 1:")
    with caplog.at_level(logging.INFO, logger="hrad"):
        hrad.solve(cornell, max_refinements=1)
    assert any(m.startswith("refinement round") for m in caplog.messages)


def test_gil_released_during_the_solve(cornell):
    done = threading.Event()
    worker = threading.Thread(target=lambda: (hrad.solve(cornell), done.set()))
    ticks = 0
    start = time.perf_counter()
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    elapsed = time.perf_counter() - start
    # A held GIL would leave this thread a handful of ticks; released, it ticks about every ms.
    assert ticks > 0.2 * elapsed / 0.001, (ticks, elapsed)


def test_reference_and_error(cornell):
    # The flat reference is a flat solve at its subdivision; the same solve has zero error.
    ref = hrad.reference(cornell, kind="flat", points=512, flat_subdiv=3)
    assert ref.kind == "flat" and ref.B.shape == (len(ref.patch), 3)
    same = hrad.solve(cornell, method="flat", flat_subdiv=3)
    err = hrad.error(same, ref)
    assert _l1_luminance(err) < 1e-12
    coarse = hrad.solve(cornell, method="flat", flat_subdiv=1)
    assert _l1_luminance(hrad.error(coarse, ref)) > 1e-3
    assert ref.to_dict()["kind"] == "flat"
    with pytest.raises(ValueError, match="kind"):
        hrad.reference(cornell, kind="exact")


def test_solve_with_reference_gathers_at_its_points(cornell):
    # reference=R: B at R's points by the final gather; error() then measures it, with the
    # leaves' constants beside it, which are those of the same solve without R.
    ref = hrad.reference(cornell, kind="flat", points=256, flat_subdiv=4)
    plain = hrad.solve(cornell)
    gathered = hrad.solve(cornell, reference=ref)
    e_plain, e = hrad.error(plain, ref), hrad.error(gathered, ref)
    assert "leaves" not in e_plain and "final gather" not in e_plain["definition"]
    assert "final gather" in e["definition"]
    assert e["leaves"]["L1"]["luminance"] == e_plain["L1"]["luminance"]
    assert e["L1"]["luminance"] != e_plain["L1"]["luminance"]
    fg = gathered.stats.to_dict()["final_gather"]
    assert fg["points"] == len(ref.patch) and fg["rays"] > 0
    # Another reference's points: the gathered values do not apply, the leaves' do.
    other = hrad.reference(cornell, kind="flat", points=128, flat_subdiv=4)
    assert "leaves" not in hrad.error(gathered, other)
    off = hrad.solve(cornell, reference=ref, gather_rays=0)
    assert hrad.error(off, ref) == e_plain
    with pytest.raises(ValueError, match="scene"):
        hrad.solve(hrad.load("cube"), reference=ref)
    with pytest.raises(ValueError, match="reference"):
        hrad.solve(cornell, reference="ref.json")


def _l1_luminance(err):
    return err["L1"]["luminance"]


def test_read_reference(tmp_path, cornell):
    path = tmp_path / "ref.json"
    subprocess.run([HRAD, "reference", "cornell", "--kind", "flat", "--flat-subdiv", "2",
                    "--points", "256", "--out", str(path)], check=True, stderr=subprocess.DEVNULL)
    ref = hrad.read_reference(str(path))
    r = hrad.solve(cornell, method="flat", flat_subdiv=2)
    assert _l1_luminance(hrad.error(r, ref)) < 1e-12
    with pytest.raises(ValueError, match="scene"):
        hrad.error(hrad.solve(hrad.load("cube"), method="flat", flat_subdiv=1), ref)


def test_render(solved):
    img = hrad.render(solved, size=(40, 30), spp=2)
    assert img.shape == (30, 40, 3) and img.dtype == np.float32
    assert np.all(np.isfinite(img)) and np.all(img >= 0)
    # Radiance of a diffuse surface is B / pi: no pixel is brighter than the brightest leaf.
    assert img.max() <= solved.leaves.B.max() / np.pi * (1 + 1e-5)
    assert img.mean() > 0
    with pytest.raises(ValueError, match="spp"):
        hrad.render(solved, spp=0)


def test_render_view_gather_as_hrad_render(cornell, solved):
    # The same choice as `hrad render --view-gather`, by the same library call: vertices by
    # default where the solve has a final gather, and the same refusals.
    small = dict(size=(24, 16), spp=1)
    default = hrad.render(solved, **small)
    assert np.array_equal(default, hrad.render(solved, view_gather="vertices", **small))
    none = hrad.render(solved, view_gather="none", **small)
    assert not np.array_equal(default, none)
    assert not np.array_equal(hrad.render(solved, view_gather="pixels", **small), default)
    # The result is left as it was: rendering again gives the same image.
    assert np.array_equal(default, hrad.render(solved, **small))
    flat = hrad.solve(cornell, method="flat", flat_subdiv=2)
    with pytest.raises(hrad.InputError, match="view_gather: the flat method has no final gather"):
        hrad.render(flat, view_gather="vertices", **small)
    flat_default = hrad.render(flat, **small)
    assert np.array_equal(flat_default, hrad.render(flat, view_gather="none", **small))
    no_gather = hrad.solve(cornell, max_links=30000, gather_rays=0)
    with pytest.raises(hrad.InputError, match="--gather-rays 0 turns off"):
        hrad.render(no_gather, view_gather="vertices", **small)
    with pytest.raises(hrad.InputError, match="'bogus' is not one of none, vertices or pixels"):
        hrad.render(solved, view_gather="bogus", **small)


def test_peak_memory_is_hrad_own_not_its_parents(tmp_path):
    # Linux keeps getrusage's ru_maxrss across exec: an hrad started by a 300 MB process used to
    # report at least 300 MB. stats.peak_memory_bytes is hrad's own high-water mark (VmHWM).
    ballast = b"\x01" * (300 << 20)  # committed pages, not a lazily zeroed mapping
    out = tmp_path / "cube.json"
    subprocess.run([HRAD, "solve", "cube", "--json", str(out)], check=True, capture_output=True)
    peak = json.loads(out.read_text())["stats"]["peak_memory_bytes"]
    assert 1 << 20 < peak < 150 << 20, peak
    assert len(ballast) == 300 << 20


def test_untrusted_answer_is_flagged_and_strict_raises():
    """A memory budget far too small for the closed hall: the answer loses more than 5% of its
    light; the result says so, and strict=True raises hrad.UntrustedError (as hrad solve exits
    with status 3)."""
    hall = hrad.load(os.path.join(SOURCE, "scenes", "hall.obj"))
    r = hrad.solve(hall, max_memory=1 << 20)
    assert r.trusted is False
    assert any("loses" in reason for reason in r.untrusted_reasons)
    assert r.to_json()["trusted"] is False
    with pytest.raises(hrad.UntrustedError, match="cannot be trusted: the answer loses"):
        hrad.solve(hall, max_memory=1 << 20, strict=True)
    ok = hrad.solve(hall, strict=True)
    assert ok.trusted is True and ok.untrusted_reasons == []
    with pytest.raises(ValueError, match="strict"):
        hrad.solve(hall, strict=1)


# Bad input never aborts the process: each case below raises hrad.InputError (a ValueError)
# with the library's message, and the module keeps working after it. A montecarlo reference on a
# scene without emitters used to reach the estimator's internal check and abort Python (exit
# 134); the scene check is now the library's, in its entry points solve and make_reference.
@pytest.fixture(scope="module")
def dark(tmp_path_factory):
    folder = tmp_path_factory.mktemp("dark")
    (folder / "dark.mtl").write_text("newmtl grey\nKd 0.5 0.5 0.5\n")
    (folder / "dark.obj").write_text("mtllib dark.mtl\nusemtl grey\nv 0 0 0\nv 1 0 0\nv 1 1 0\n"
                                     "v 0 1 0\nf 1 2 3 4\n")
    return hrad.load(str(folder / "dark.obj"))


def refused(call, match):
    with pytest.raises(hrad.InputError, match=match):
        call()


def test_montecarlo_reference_without_emitters_raises(dark):
    refused(lambda: hrad.reference(dark, kind="montecarlo", points=16, samples=4),
            "the scene has no emitter")
    refused(lambda: hrad.reference(dark, kind="flat", points=16, flat_subdiv=1),
            "the scene has no emitter")


def test_solve_without_emitters_raises_as_the_cli_refuses(dark, tmp_path):
    for method in ("flat", "hierarchical"):
        with pytest.raises(hrad.InputError) as e:
            hrad.solve(dark, method=method)
        assert "the scene has no emitter" in str(e.value)
    cli = subprocess.run([HRAD, "solve", dark.name], capture_output=True, text=True)
    assert cli.returncode == 2 and f"hrad: error: {e.value}" in cli.stderr


def test_solve_refuses_bad_options_one_case_each(cornell):
    refused(lambda: hrad.solve(cornell, no_such_option=1), "^no_such_option: unknown option$")
    refused(lambda: hrad.solve(cornell, quadrature=17), r"^quadrature: 17 is out of range \[1, 16\]")
    refused(lambda: hrad.solve(cornell, min_area="big"), "^min_area: takes a number")
    refused(lambda: hrad.solve(cornell, rays=1.5), "^rays: takes an integer")
    refused(lambda: hrad.solve(cornell, tol=None), "^tol: takes a bool, int, float or str")
    refused(lambda: hrad.solve(cornell, method="flat", oracle="f"),
            "^oracle: applies to the hierarchical method only, not to flat")
    refused(lambda: hrad.solve(cornell, flat_subdiv=2),
            "^flat_subdiv: applies to the flat method only, not to hierarchical")
    refused(lambda: hrad.solve(cornell, method="flat", solver="gather-gs"),
            "^solver: 'gather-gs' is not a flat solver")
    refused(lambda: hrad.solve(cornell, solver="southwell"),
            "^solver: 'southwell' is not a hierarchical solver")
    refused(lambda: hrad.solve(cornell, method="exact"), "^method: 'exact' is not one of")
    refused(lambda: hrad.solve(cornell, clustering="spheres"), "^clustering: 'spheres' is not one of")
    # The process is alive and the module still works.
    assert hrad.solve(cornell, method="flat", flat_subdiv=1).trusted


def test_reference_refuses_bad_options_one_case_each(cornell):
    refused(lambda: hrad.reference(cornell, kind="exact"), "^kind: 'exact' is not one of flat, montecarlo")
    refused(lambda: hrad.reference(cornell, no_such=1), "^no_such: unknown option$")
    refused(lambda: hrad.reference(cornell, samples=0), r"^samples: 0 is out of range \[1, ")
    refused(lambda: hrad.reference(cornell, flat_subdiv=300), r"^flat_subdiv: 300 is out of range")
    refused(lambda: hrad.reference(cornell, points=-1), r"^points: -1 is out of range")
    refused(lambda: hrad.reference(cornell, points="many"), "^points: takes an integer")
    refused(lambda: hrad.reference(cornell, kind="flat", samples=8),
            "^samples: applies to the montecarlo kind only, not to flat")
    refused(lambda: hrad.reference(cornell, kind="montecarlo", flat_subdiv=2),
            "^flat_subdiv: applies to the flat kind only, not to montecarlo")
    ref = hrad.reference(cornell, kind="montecarlo", points=64, min_points=1, samples=4, threads=1)
    assert ref.kind == "montecarlo" and ref.to_dict()["settings"]["samples"] == 4


def test_reference_options_table_has_the_cli_defaults():
    rows = {r["name"]: r for r in hrad.reference_options()}
    assert set(rows) == {"kind", "samples", "flat-subdiv", "rays", "ff-tol", "points",
                         "min-points", "threads", "seed"}
    assert rows["kind"]["choices"] == ["flat", "montecarlo"] and rows["kind"]["default"] == "flat"
    assert rows["samples"]["kinds"] == ["montecarlo"] and rows["samples"]["default"] == "256"
    assert rows["points"]["default"] == "4096" and rows["flat-subdiv"]["max"] == 256


def test_flat_solve_progress_reaches_the_callback(cornell):
    messages = []
    hrad.solve(cornell, method="flat", flat_subdiv=2, progress=messages.append)
    assert messages and messages[-1].startswith("flat form-factor matrix, ")
    assert messages[-1].endswith(": 100%")
