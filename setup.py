"""Builds the extension landscape._landscape with the project's CMake (see pyproject.toml).

LANDSCAPE_BUILD_DIR reuses an existing CMake build folder (make test does: the package is then
what the tests ran); otherwise a folder of its own under build/pip is configured.
"""
import os
import pathlib
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = pathlib.Path(os.environ.get("LANDSCAPE_BUILD_DIR", ROOT / "build" / "pip")).resolve()
        if not (build / "CMakeCache.txt").exists():
            subprocess.check_call(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                                   "-DLANDSCAPE_BUILD_TESTS=OFF", "-DLANDSCAPE_BUILD_BENCHMARKS=OFF",
                                   f"-DPYTHON_EXECUTABLE={sys.executable}"])
        jobs = str(os.cpu_count() or 1)
        subprocess.check_call(["cmake", "--build", str(build), "--target", "_landscape", "-j", jobs])
        built = list((build / "python" / "landscape").glob("_landscape*.so"))
        if len(built) != 1:
            raise RuntimeError(f"expected one _landscape*.so in {build}/python/landscape, found {built}")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], target)


setup(
    packages=["landscape"],
    package_dir={"": "python"},
    ext_modules=[Extension("landscape._landscape", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
