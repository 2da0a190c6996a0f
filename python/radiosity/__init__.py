"""radiosity: the view-independent radiosity solver from Python.

A thin layer over the C++ extension ``_radiosity`` (pybind11): the same loading, meshing,
solving and writing as the ``radiosity`` command line, with NumPy arrays out.

    import radiosity
    scene = radiosity.load_scene("data/cornell_box/cornell_box.toml")
    scene.materials[0].rho = (0.2, 0.2, 0.2)     # edits change the scene
    scene.lights                                 # point lights: position, power, colour
    bake = scene.bake(patch_size=140, element_size=70)
    bake.radiosity          # (elements, 3) float64, B in W/m^2 per channel
    bake.irradiance         # (elements, 3) float64, H (incident) in W/m^2
    bake.illuminance        # (elements,) lx; luminous_exitance lm/m^2, luminance cd/m^2
    bake.surfaces()         # {name: {"area", "rho", "emission", "radiosity"}}: surfaces.csv
    bake.report             # iterations, residual, energy, times, settings, warnings
    bake.write("out.vtp"); bake.export("out.glb"); bake.render("out.png")
    radiosity.read_solution("out.vtp").export("out.ply")   # any .vtp, written by the CLI too
    scene.reference_surfaces(rel_error=0.01)     # the independent path tracer, per surface
    scene.reference_points(points, normals)      # ... and at points: H, B, lx with errors

Bad input raises ValueError with the C++ message, which names the file and line
("scene.toml:12: ..."); a bad argument value raises ValueError, a failure while working
RuntimeError. Bakes release the GIL; Ctrl-C stops a bake and raises KeyboardInterrupt.
Units: lengths in the scene's unit (Scene.unit), areas in m^2, radiometric values in
W/m^2 per RGB channel (docs/conventions.md).
"""

import os as _os

_here = _os.path.dirname(_os.path.abspath(__file__))
# Images are written through OpenImageIO in a module opened on first use (librad_oiio.so);
# an installed package carries its own copy, a build tree finds the build's.
_oiio = _os.path.join(_here, "librad_oiio.so")
if "RAD_OIIO_MODULE" not in _os.environ and _os.path.exists(_oiio):
    _os.environ["RAD_OIIO_MODULE"] = _oiio

from ._radiosity import Bake, Light, Material, Scene, Solution, photometric  # noqa: E402
from . import _radiosity  # noqa: E402

__version__ = "0.1.0"
__all__ = ["load_scene", "read_solution", "photometric", "Scene", "Bake", "Solution", "Material", "Light"]


def load_scene(path, unit="m"):
    """Reads a scene: a .toml scene file (docs/scene-format.md), a bare .obj (with its .mtl)
    or a bare .gltf/.glb.

    ``unit`` is the length unit of a bare OBJ's coordinates (m, cm, mm, km, in, ft); a
    .toml names its own. Raises ValueError naming the file and line for bad input.
    """
    return _radiosity._load_scene(_os.fspath(path), unit)


def read_solution(path):
    """Reads a .vtp written by ``radiosity bake`` or ``Bake.write``: a Solution with its cell
    arrays, metadata and cameras, and write / export / render like a Bake's. Raises
    ValueError naming the file for a missing or damaged one."""
    return _radiosity._read_solution(_os.fspath(path))


def _surfaces(self):
    """Per-surface area (m^2) and area-weighted mean reflectance, emission and radiosity
    (W/m^2, r/g/b tuples): the numbers of ``radiosity bake --surfaces``, keyed by surface
    name in the scene's order."""
    return {s["name"]: {k: v for k, v in s.items() if k != "name"} for s in self.surface_summaries()}


Bake.surfaces = _surfaces


def _material(self, name):
    """The material called ``name`` (KeyError if none)."""
    for m in self.materials:
        if m.name == name:
            return m
    raise KeyError("no material named %r (the scene has: %s)" % (name, ", ".join(m.name for m in self.materials)))


Scene.material = _material
