"""pip's way in: builds the `_radiosity` target with CMake and puts it in the package.

    pip install .                          # needs network for the build backend
    pip install --no-build-isolation .     # offline, with the system's setuptools/wheel

The extension is built in build/pip (RAD_CMAKE_BUILD_DIR names another folder, e.g. an
existing build/release, to reuse it); CMAKE_BUILD_PARALLEL_LEVEL sets the jobs (default 2).
The image module librad_oiio.so is copied beside the extension (radiosity/__init__.py
points RAD_OIIO_MODULE at it).
"""
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = os.path.abspath(os.environ.get("RAD_CMAKE_BUILD_DIR") or os.path.join(ROOT, "build", "pip"))
        if not os.path.exists(os.path.join(build_dir, "CMakeCache.txt")):
            subprocess.check_call(["cmake", "-S", ROOT, "-B", build_dir, "-G", "Ninja",
                                   "-DCMAKE_BUILD_TYPE=Release", "-DRAD_BUILD_TESTS=OFF",
                                   "-DRAD_BUILD_BENCH=OFF", "-DRAD_BUILD_PYTHON=ON",
                                   "-DPython_EXECUTABLE=" + sys.executable])
        env = dict(os.environ)
        env.setdefault("CMAKE_BUILD_PARALLEL_LEVEL", "2")
        subprocess.check_call(["cmake", "--build", build_dir, "--target", "_radiosity"], env=env)
        package = os.path.join(build_dir, "python", "radiosity")
        built = [f for f in os.listdir(package) if f.startswith("_radiosity") and f.endswith(".so")]
        if len(built) != 1:
            raise RuntimeError("%s: expected one _radiosity*.so, found %s" % (package, built))
        dest = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(dest), exist_ok=True)
        shutil.copyfile(os.path.join(package, built[0]), dest)
        oiio = os.path.join(build_dir, "apps", "radiosity", "librad_oiio.so")
        shutil.copyfile(oiio, os.path.join(os.path.dirname(dest), "librad_oiio.so"))


setup(
    packages=["radiosity"],
    package_dir={"radiosity": "python/radiosity"},
    ext_modules=[CMakeExtension("radiosity._radiosity")],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
