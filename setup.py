"""pip front end of the priortrack Python package: `python3 -m pip install --no-build-isolation .`

The extension is the CMake target priortrack_python (python/CMakeLists.txt), configured and
built in build-pip/ (PRIORTRACK_PIP_BUILD_DIR) with the interpreter running pip; nothing is
downloaded: CMake, a C++20 compiler, the Debian -dev packages of scripts/setup.sh, pybind11 and
setuptools must be installed (Debian's python3-setuptools works, hence --no-build-isolation).
"""
import os
import pathlib
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        target = pathlib.Path(self.get_ext_fullpath(ext.name)).resolve()
        build = pathlib.Path(os.environ.get("PRIORTRACK_PIP_BUILD_DIR", ROOT / "build-pip")).resolve()
        configure = ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                     "-DBUILD_TESTING=OFF", "-DBUILD_BENCHMARKS=OFF", "-DPRIORTRACK_PYTHON=ON",
                     f"-DPython3_EXECUTABLE={sys.executable}"]
        if shutil.which("ninja") and not (build / "CMakeCache.txt").exists():
            configure += ["-G", "Ninja"]
        if shutil.which("ccache"):
            configure.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
        subprocess.run(configure, check=True)
        subprocess.run(["cmake", "--build", str(build), "--target", "priortrack_python",
                        "-j", str(os.cpu_count() or 2)], check=True)
        built = sorted((build / "python" / "priortrack").glob("_priortrack*.so"))
        if not built:
            raise RuntimeError(f"priortrack: the build left no _priortrack*.so in {build / 'python' / 'priortrack'}")
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built[0], target)


setup(
    name="priortrack",
    version="0.1.0",
    description="Learned priors of human motion (GPLVM, GPDM, Balanced GPDM) and 3D tracking from 2D joints",
    packages=["priortrack"],
    package_dir={"": "python"},
    ext_modules=[CMakeExtension("priortrack._priortrack")],
    cmdclass={"build_ext": CMakeBuild},
    python_requires=">=3.9",
    zip_safe=False,
    # setuptools' own build folders beside the CMake one, not in ./build (the README's build).
    options={"build": {"build_base": "build-pip/setuptools"}},
)
