"""The Python module against the CLI and against physics (issue 15, item 5).

Run from the repository root with the build's package on the path:
    PYTHONPATH=build/release/python python3 -m pytest -q tests/python
(CTest does that: Python.Pytest). RAD_BINARY names the `radiosity` binary to compare
with; without it the build tree's is used.
"""

import csv
import os
import re
import struct
import subprocess

import numpy as np
import pytest

import radiosity

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORNELL = os.path.join(ROOT, "data", "cornell_box", "cornell_box.toml")
ROOM = os.path.join(ROOT, "data", "room", "room.toml")
# Coarse sizes: each bake well under a second.
CORNELL_SIZES = dict(patch_size=140, element_size=70)
ROOM_SIZES = dict(patch_size=1.0, element_size=0.5)


def radiosity_binary():
    exe = os.environ.get("RAD_BINARY") or os.path.join(ROOT, "build", "release", "apps", "radiosity", "radiosity")
    if not os.path.exists(exe):
        pytest.skip("no radiosity binary at %s" % exe)
    return exe


def g10(v):
    """A number as the CLI's surfaces CSV prints it (%.10g)."""
    return "%.10g" % v


@pytest.fixture(scope="module")
def cornell_bake():
    return radiosity.load_scene(CORNELL).bake(threads=2, seed=3, **CORNELL_SIZES)


def test_cornell_box_matches_the_cli_digit_for_digit(tmp_path, cornell_bake):
    out = tmp_path / "cli.vtp"
    table = tmp_path / "surfaces.csv"
    subprocess.run([radiosity_binary(), "bake", CORNELL, "-o", str(out), "--surfaces", str(table), "-q",
                    "--patch-size", "140", "--element-size", "70", "--threads", "2", "--seed", "3"],
                   check=True, capture_output=True)
    with open(table, newline="") as f:
        rows = list(csv.DictReader(f))
    surfaces = cornell_bake.surfaces()
    assert [r["surface"] for r in rows] == list(surfaces)
    assert len(rows) >= 8
    for r in rows:
        s = surfaces[r["surface"]]
        assert g10(s["area"]) == r["area"], r["surface"]
        for i, c in enumerate("rgb"):
            assert g10(s["rho"][i]) == r["rho_" + c], r["surface"]
            assert g10(s["emission"][i]) == r["E_" + c], r["surface"]
            assert g10(s["radiosity"][i]) == r["B_" + c], r["surface"]
    # And the CSV written from Python is the CLI's, byte for byte.
    mine = tmp_path / "mine.csv"
    cornell_bake.write_surfaces_csv(mine)
    assert mine.read_bytes() == table.read_bytes()
    # The per-surface means are the area-weighted means of the per-element arrays, hidden
    # parts (under the blocks) counted with B = 0.
    b, area, surf = cornell_bake.radiosity, cornell_bake.element_area, cornell_bake.element_surface
    hidden = cornell_bake.surface_hidden_area
    assert hidden.sum() > 0  # the blocks stand on the floor
    for k, name in enumerate(cornell_bake.surface_names):
        sel = surf == k
        assert sel.any(), name
        whole = area[sel].sum() + hidden[k]
        mean = (b[sel] * area[sel, None]).sum(axis=0) / whole
        # The same sums in another order and unit: rounding only (1e-12 relative).
        np.testing.assert_allclose(mean, surfaces[name]["radiosity"], rtol=1e-12)
        np.testing.assert_allclose(whole, surfaces[name]["area"], rtol=1e-12)


def test_arrays_have_the_right_shapes_and_dtypes(cornell_bake):
    n = cornell_bake.report["elements"]
    assert n > 0
    for name in ("radiosity", "irradiance", "unshot", "element_centroid", "element_normal"):
        a = getattr(cornell_bake, name)
        assert a.shape == (n, 3), name
        assert a.dtype == np.float64, name
    assert cornell_bake.element_area.shape == (n,)
    assert cornell_bake.element_area.dtype == np.float64
    assert cornell_bake.element_surface.dtype == np.int32
    assert cornell_bake.element_surface.shape == (n,)
    for name in ("radiosity", "element_area", "element_surface", "element_material", "element_centroid"):
        assert getattr(cornell_bake, name).flags.c_contiguous, name
    # Every surface has elements and the element values differ: not one value broadcast.
    assert set(cornell_bake.element_surface) == set(range(len(cornell_bake.surface_names)))
    assert len(set(cornell_bake.element_area)) > 1
    # The box's floor is 556 x 559 mm: the area is in m^2 whatever the scene unit.
    total = cornell_bake.element_area.sum()
    assert 1.5 < total < 2.5
    np.testing.assert_allclose(np.linalg.norm(cornell_bake.element_normal, axis=1), 1.0, atol=1e-12)
    r = cornell_bake.report
    assert r["converged"] and r["stop_reason"] == "tolerance"
    assert r["iterations"] > 0 and r["residual"] < 1e-2
    e = r["energy_W_summed_over_channels"]
    # Balance: emitted = absorbed + escaped + unshot, exact up to rounding (docs/conventions.md).
    assert abs(e["emitted"] - e["absorbed"] - e["escaped"] - e["unshot"]) < 1e-9 * e["emitted"]
    assert r["seconds"]["total"] > 0
    assert r["settings"]["settings.patch_size"] == "140"


def test_photometric_arrays_are_683_lm_per_W_times_cie_y(cornell_bake):
    # Rec.709 luminance weights (ITU-R BT.709) and K_m = 683 lm/W, written out here by hand.
    y = np.array([0.2126, 0.7152, 0.0722])
    np.testing.assert_allclose(cornell_bake.illuminance, 683 * cornell_bake.irradiance @ y, rtol=1e-14)
    np.testing.assert_allclose(cornell_bake.luminous_exitance, 683 * cornell_bake.radiosity @ y, rtol=1e-14)
    np.testing.assert_allclose(cornell_bake.luminance, 683 * cornell_bake.radiosity @ y / np.pi, rtol=1e-14)
    assert cornell_bake.illuminance.shape == (cornell_bake.report["elements"],)
    # White (1, 1, 1) W per channel is 683 lm; any leading shape.
    np.testing.assert_allclose(radiosity.photometric([1.0, 1.0, 1.0]), 683.0, rtol=1e-15)
    assert radiosity.photometric(np.ones((2, 4, 3))).shape == (2, 4)
    with pytest.raises(ValueError, match="shape"):
        radiosity.photometric(np.ones((3, 2)))


def test_twice_the_light_power_gives_twice_the_radiosity():
    scene = radiosity.load_scene(ROOM)
    assert len(scene.lights) == 1
    assert not any(any(m.emission) for m in scene.materials)  # the point light is the only source
    one = scene.bake(threads=2, **ROOM_SIZES)
    scene.lights[0].power = 2 * scene.lights[0].power
    assert scene.lights[0].power == 200.0
    two = scene.bake(threads=2, **ROOM_SIZES)
    # Transport is linear in the source: every step scales by 2 exactly in binary, and the
    # stopping rules are relative; 1e-9 leaves room for summation order only.
    np.testing.assert_allclose(two.radiosity, 2 * one.radiosity, rtol=1e-9, atol=0)
    np.testing.assert_allclose(two.irradiance, 2 * one.irradiance, rtol=1e-9, atol=0)
    assert one.radiosity.max() > 0


def test_zero_reflectance_leaves_only_the_emission(cornell_bake):
    scene = radiosity.load_scene(CORNELL)
    for m in scene.materials:
        m.rho = 0.0
    assert all(m.rho == (0.0, 0.0, 0.0) for m in scene.materials)
    b = scene.bake(threads=2, **CORNELL_SIZES)
    emission = np.array([scene.materials[k].emission for k in b.element_material])
    # B = E + rho H with rho = 0: exactly E, although light still arrives (H > 0).
    np.testing.assert_array_equal(b.radiosity, emission)
    assert emission.max() > 0 and b.irradiance.max() > 0
    # The light's surface keeps its emission, the rest is black.
    assert (b.radiosity[emission.sum(axis=1) == 0] == 0).all()


def test_editing_a_material_changes_only_the_new_bake(cornell_bake):
    scene = radiosity.load_scene(CORNELL)
    before = scene.bake(threads=2, seed=3, **CORNELL_SIZES)
    white = [m for m in scene.materials if m.emission == (0.0, 0.0, 0.0)][0]
    white.rho = (0.1, 0.1, 0.1)
    after = scene.bake(threads=2, seed=3, **CORNELL_SIZES)
    # Less reflection: less light everywhere; the first bake kept its own copy of the scene.
    assert after.radiosity.sum() < before.radiosity.sum()
    np.testing.assert_array_equal(before.radiosity, cornell_bake.radiosity)


def test_progress_is_reported_and_its_exceptions_abort_the_bake():
    scene = radiosity.load_scene(CORNELL)
    seen = []
    scene.bake(threads=2, progress=seen.append, **CORNELL_SIZES)
    assert seen and {"iteration", "unshot_fraction", "elapsed_seconds"} <= set(seen[-1])

    class Stop(Exception):
        pass

    def stop(p):
        raise Stop()

    with pytest.raises(Stop):
        scene.bake(threads=2, progress=stop, **CORNELL_SIZES)


def test_a_bake_releases_the_gil():
    import threading
    import time

    scene = radiosity.load_scene(CORNELL)
    done = {}

    def work():
        t0 = time.perf_counter()
        done["bake"] = scene.bake(threads=2)  # the default sizes: about a second
        done["seconds"] = time.perf_counter() - t0

    worker = threading.Thread(target=work)
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.005)
    worker.join()
    assert "bake" in done
    # With the GIL held through the bake this thread would wake about once (a progress
    # callback takes the GIL only on the bake's own thread); released, it ticks every
    # 5 ms or so -- a quarter of that leaves room for a loaded machine.
    assert done["seconds"] > 0.2
    assert ticks > done["seconds"] / 0.005 / 4


def test_ctrl_c_stops_a_bake():
    import _thread
    import threading
    import time

    scene = radiosity.load_scene(CORNELL)
    threading.Timer(0.3, _thread.interrupt_main).start()  # SIGINT's effect, as Ctrl-C
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        scene.bake(threads=2, element_size=10)  # ~6 s uninterrupted (30k elements)
    # Stopped at the next progress check (about every 0.25 s), not at the end.
    assert time.perf_counter() - t0 < 3


def test_reference_points_give_the_point_light_closed_form():
    # rho = 0 everywhere: the irradiance is the point light's direct term alone,
    # H = P / (4 pi) cos(theta) / d^2 per channel (white 100 W at (2, 2.2, 2.5), room in m).
    scene = radiosity.load_scene(ROOM)
    for m in scene.materials:
        m.rho = 0.0
    light = np.array(scene.lights[0].position)
    pts = np.array([[0.8, 0.0, 1.0], [3.5, 0.0, 4.5], [0.0, 1.0, 1.0], [2.0, 0.0, 2.5]])
    normals = np.array([[0, 1, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    r = scene.reference_points(pts, normals, samples=4, threads=2)
    d = light - pts
    d2 = (d * d).sum(axis=1)
    hand = 100 / (4 * np.pi) * (d * normals).sum(axis=1) / d2 ** 1.5
    hand[3] = 0  # under the table: in its shadow
    # One shadow ray per light is exact (no variance): rounding only.
    np.testing.assert_allclose(r["irradiance"], np.repeat(hand[:, None], 3, axis=1), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r["illuminance"], 683 * hand, rtol=1e-9, atol=1e-9)
    assert r["irradiance"].shape == (4, 3) and r["surface"].dtype == np.int32
    assert (r["surface"] >= 0).all() and r["stop_reason"] == "samples"

    # The bake's direct term at the element centroids is the same, shadows included: two
    # independent codes (the solver's point-light shot, the tracer's next-event estimate).
    b = scene.bake(threads=2, **ROOM_SIZES)
    floor = b.element_surface == b.surface_names.index("floor")
    c, n = b.element_centroid[floor], b.element_normal[floor]
    at = scene.reference_points(c, n, samples=1, threads=2)
    np.testing.assert_allclose(b.irradiance[floor], at["irradiance"], rtol=1e-9, atol=1e-12)
    assert (b.irradiance[floor] == 0).any() and (b.irradiance[floor] > 0).any()  # shadow and light


def test_reference_surfaces_without_reflection_are_the_emission():
    scene = radiosity.load_scene(CORNELL)
    for m in scene.materials:
        m.rho = 0.0
    ref = scene.reference_surfaces(samples=8, threads=2)
    bake = scene.bake(threads=2, **CORNELL_SIZES).surfaces()
    assert list(ref["surfaces"]) == list(bake)
    for name, s in ref["surfaces"].items():
        # B = E exactly in both, per surface (areas from the input polygons vs the elements).
        assert s["radiosity"] == s["emission"], name
        np.testing.assert_allclose(bake[name]["radiosity"], s["radiosity"], rtol=1e-12, atol=0)
        np.testing.assert_allclose(bake[name]["area"], s["area"], rtol=1e-9)
    assert max(ref["surfaces"]["light"]["radiosity"]) > 0
    with pytest.raises(ValueError, match="rel_error"):
        scene.reference_surfaces(rel_error=2)


def test_bad_scene_file_raises_with_file_and_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('unit = "m"\n\n[[mesh]]\nfile = 3\n')
    with pytest.raises(ValueError) as e:
        radiosity.load_scene(bad)
    # The C++ message as it is: the file, the line of `file = 3`, what is wrong.
    assert str(e.value) == str(bad) + ":4: 'file' must be a string, not an integer"
    obj = tmp_path / "bad.obj"
    obj.write_text("v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(ValueError, match="^" + re.escape(str(obj)) + ":2: 'v' needs 3 coordinates"):
        radiosity.load_scene(obj)
    with pytest.raises(ValueError, match="nope.toml"):
        radiosity.load_scene(tmp_path / "nope.toml")


def test_unphysical_edits_are_refused_at_the_bake():
    scene = radiosity.load_scene(CORNELL)
    scene.materials[0].rho = 1.0
    with pytest.raises(ValueError, match="cornell_box.*reflectance 1 is outside"):
        scene.bake(**CORNELL_SIZES)
    with pytest.raises(ValueError, match="3 values"):
        scene.materials[0].rho = (0.5, 0.5)
    scene.materials[0].rho = np.float32(0.25)  # NumPy numbers and arrays are taken too
    assert scene.materials[0].rho == (0.25, 0.25, 0.25)
    scene.materials[0].emission = np.array([1.0, 2.0, 3.0])
    assert scene.materials[0].emission == (1.0, 2.0, 3.0)
    with pytest.raises(ValueError, match="finite"):
        scene.materials[0].rho = float("nan")
    with pytest.raises(ValueError, match="element_size"):
        radiosity.load_scene(CORNELL).bake(element_size=-1)
    with pytest.raises(ValueError, match="solver"):
        radiosity.load_scene(CORNELL).bake(solver="magic", **CORNELL_SIZES)


def test_exports_write_readable_files(tmp_path, cornell_bake):
    glb = tmp_path / "box.glb"
    cornell_bake.export(glb, exposure=1.0)
    data = glb.read_bytes()
    magic, version, length = struct.unpack("<4sII", data[:12])
    assert magic == b"glTF" and version == 2 and length == len(data)
    ply = tmp_path / "box.ply"
    cornell_bake.export(ply, triangulate=True)
    header = ply.read_bytes().split(b"end_header")[0].decode()
    assert "format binary_little_endian" in header
    assert "element face" in header
    obj = tmp_path / "box.obj"
    cornell_bake.export(obj, onto="input")
    assert obj.read_text().count("\nf ") > 10 and (tmp_path / "box.mtl").exists()
    vtp = tmp_path / "box.vtp"
    cornell_bake.write(vtp)
    assert b"<VTKFile" in vtp.read_bytes()[:200]
    with pytest.raises(RuntimeError, match="unsupported export format"):
        cornell_bake.export(tmp_path / "box.xyz")
    with pytest.raises(ValueError, match="at most one"):
        cornell_bake.export(glb, exposure_ev=0, white=10)


def test_a_vtp_reads_back_and_exports_like_the_bake(tmp_path, cornell_bake):
    vtp = tmp_path / "box.vtp"
    cornell_bake.write(vtp)
    sol = radiosity.read_solution(vtp)
    # Float64 arrays in the file: exactly the bake's values, cell = element.
    np.testing.assert_array_equal(sol.radiosity, cornell_bake.radiosity)
    np.testing.assert_array_equal(sol.irradiance, cornell_bake.irradiance)
    np.testing.assert_array_equal(sol.cell_surface, cornell_bake.element_surface)
    assert sol.surface_names == cornell_bake.surface_names and sol.unit == "mm"
    for key, value in cornell_bake.report["settings"].items():
        assert sol.metadata[key] == value, key
    assert [c["name"] for c in sol.cameras] == ["front"]
    np.testing.assert_array_equal(cornell_bake.solution.radiosity, cornell_bake.radiosity)
    # Outputs from the file are the bake's: the same exposure, the same bytes.
    cornell_bake.export(tmp_path / "a.ply", exposure_ev=0)
    sol.export(tmp_path / "b.ply", exposure_ev=0)
    assert (tmp_path / "a.ply").read_bytes() == (tmp_path / "b.ply").read_bytes()
    np.testing.assert_array_equal(sol.render(camera=0, width=16, height=12, samples=1),
                                  cornell_bake.render(camera=0, width=16, height=12, samples=1))
    with pytest.raises(ValueError, match="nothing.vtp"):
        radiosity.read_solution(tmp_path / "nothing.vtp")


def test_render_returns_the_radiance_and_writes_a_png(tmp_path, cornell_bake):
    png = tmp_path / "front.png"
    img = cornell_bake.render(png, camera="front", width=40, height=30, samples=1)
    assert img.shape == (30, 40, 3) and img.dtype == np.float32
    # L = B / pi: the picture's brightest pixel is no brighter than the brightest element.
    assert 0 < img.max() <= cornell_bake.radiosity.max() / np.pi * (1 + 1e-6)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="no camera named"):
        cornell_bake.render(camera="side", width=8, height=8)


IES_ROOM = os.path.join(ROOT, "data", "ies_room", "ies_room.toml")
DOWNLIGHT = os.path.join(ROOT, "data", "luminaires", "downlight_cos2.ies")
IES_ROOM_SIZES = dict(patch_size=1.0, element_size=0.5)


def test_grids_match_the_cli_grid_csv(tmp_path):
    """The work plane of data/ies_room from Python equals the CLI's grid CSV (its digits)."""
    scene = radiosity.load_scene(IES_ROOM)
    assert [g["name"] for g in scene.grids] == ["workplane"]
    grids = scene.bake(threads=2, **IES_ROOM_SIZES).grids(threads=2)
    out = tmp_path / "room.vtp"
    subprocess.run([radiosity_binary(), "bake", IES_ROOM, "-o", str(out), "-q", "--patch-size", "1",
                    "--element-size", "0.5", "--threads", "2"], check=True, capture_output=True)
    with open(tmp_path / "room.grid-workplane.csv", newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    header, rows = rows[0], rows[1:]
    g = grids[0]
    assert len(rows) == len(g["illuminance"]) == 48
    lux = header.index([h for h in header if h.startswith("illuminance")][0])
    for i, r in enumerate(rows):
        assert float(r[lux]) == pytest.approx(g["illuminance"][i], rel=1e-8), i
        assert float(r[0]) == pytest.approx(g["positions"][i][0], abs=1e-12)
    st = g["statistics"]
    assert st["Emin"] == pytest.approx(g["illuminance"].min(), rel=1e-12)
    assert st["Eavg"] == pytest.approx(g["illuminance"].mean(), rel=1e-12)
    assert st["U0"] == pytest.approx(st["Emin"] / st["Eavg"], rel=1e-12)
    np.testing.assert_allclose(g["irradiance"], g["direct"] + g["indirect"], rtol=1e-12, atol=0)


def test_a_luminaire_added_from_python_lights_a_point_as_its_table_says():
    """A black room (rho = 0: no inter-reflection) and the cos^2 downlight 2 m above a floor
    point: E = I(0) / d^2 = 716.20 / 4 lx straight below, I(gamma) cos(gamma) / r^2 beside."""
    scene = radiosity.load_scene(ROOM)
    for m in scene.materials:
        m.rho = 0.0
        m.emission = 0.0
    for light in scene.lights:
        light.power = 0.0
    lum = scene.add_luminaire(DOWNLIGHT, (1.0, 2.0, 1.0))
    assert lum.power > 0
    b = scene.bake(threads=2, **ROOM_SIZES)
    # Beside: 2 m down and 2 tan(30 deg) across, gamma = 30 deg, a published angle.
    dx = 2 * np.tan(np.radians(30))
    pts = np.array([[1.0, 0.0, 1.0], [1.0 + dx, 0.0, 1.0]])
    r = b.evaluate_points(pts, np.array([[0, 1, 0], [0, 1, 0]]), threads=2)
    r30 = 2 / np.cos(np.radians(30))
    hand = np.array([716.20 / 4, 537.15 * np.cos(np.radians(30)) / r30 ** 2])
    np.testing.assert_allclose(r["illuminance"], hand, rtol=1e-9)
    np.testing.assert_array_equal(r["indirect"], np.zeros((2, 3)))
    flux = b.luminous_flux
    assert flux["lamps"] == pytest.approx(1501.911, rel=1e-5)  # the table's flux (luminaire tests)


def test_grid_and_quantity_edits_are_checked():
    scene = radiosity.load_scene(ROOM)
    g = scene.add_grid("floor", (0, 0.01, 0), (2, 0, 0), (0, 0, 1), 0.5)
    assert g["positions"].shape == (8, 3)
    assert g["positions"][0] == pytest.approx([0.25, 0.01, 0.25])
    with pytest.raises(ValueError, match="already exists"):
        scene.add_grid("floor", (0, 0, 0), (1, 0, 0), (0, 0, 1), 0.5)
    scene.quantities = "photometric"
    assert scene.quantities == "photometric"
    with pytest.raises(ValueError, match="radiometric"):
        scene.quantities = "lumens"
    with pytest.raises(ValueError):
        scene.add_luminaire(os.path.join(ROOT, "data", "room", "room.toml"), (0, 1, 0))
