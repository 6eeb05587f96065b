"""Builds the `skein` wheel through CMake (docs/python.md, "Installing as a wheel").

setuptools is only the packer: the extension skein._skein and the `skein` tool are CMake targets
(skein_python, skein) of this repository, built in a CMake build folder, then copied into the
package with the scenario files and the meshes they name:

    skein/*.py                      python/skein/ (the pure-Python files)
    skein/_skein.<EXT_SUFFIX>       the extension (links Debian's shared Bullet, FCL, OSMesa, Clp ...)
    skein/bin/skein                 the C++ tool, run by the `skein` console script (skein/_launcher.py)
    skein/data/scenarios/*.yaml     scenarios/, skein.scenarios.path("case3")
    skein/data/assets/              assets/, the meshes the scenarios name (mesh: obstacles/cube.obj)
    skein/_installation.py          written here: says where the above are (the build tree's own
                                    version, written by python/CMakeLists.txt, names the repository)

The build folder: SKEIN_WHEEL_BUILD_DIR (relative to the source tree) or build-wheel/. A folder
that is configured already (has CMakeCache.txt) must be one of this source tree, for the Python
that runs this build; it is reused, and only the two targets are brought up to date (CI passes
its build/, which is built already). An empty or new folder is configured here: Release, without
tests and benchmarks, for this interpreter; SKEIN_WHEEL_CMAKE_ARGS adds arguments (e.g.
-DCMAKE_CXX_COMPILER_LAUNCHER=ccache). Jobs: CMAKE_BUILD_PARALLEL_LEVEL, else SKEIN_JOBS, else
every core. CMAKE names another cmake program than the one on PATH.

A wheel built here is for this machine's distribution (Debian 12): the extension and the tool
link the shared libraries of Debian packages, which a machine installing it must have (the
packages of scripts/setup.sh). It is not a manylinux wheel.
"""

import os
import re
import shlex
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py
from setuptools.command.sdist import sdist
from setuptools.errors import ExecError, SetupError

ROOT = Path(__file__).resolve().parent
TARGETS = ("skein_python", "skein")


def project_version():
    """The version, written once in CMakeLists.txt (docs/contributing.md)."""
    text = (ROOT / "CMakeLists.txt").read_text()
    m = re.search(r"project\(\s*skein\s+VERSION\s+([0-9][0-9.]*)", text)
    if not m:
        raise SetupError(f"{ROOT / 'CMakeLists.txt'}: no 'project(skein VERSION X.Y.Z' line")
    return m.group(1)


def cmake_build_dir():
    given = os.environ.get("SKEIN_WHEEL_BUILD_DIR", "")
    d = Path(given) if given else Path("build-wheel")
    return (d if d.is_absolute() else ROOT / d).resolve()


def cache_value(cache, key):
    m = re.search(rf"^{re.escape(key)}:[A-Z]+=(.*)$", cache, re.M)
    return m.group(1) if m else None


def run(args, what):
    """Runs a command with its output shown as it comes; when it fails, raises ExecError whose
    message repeats the command's error lines (a compile error scrolls off in a long build, and
    pip shows the last lines first)."""
    printable = " ".join(shlex.quote(str(a)) for a in args)
    print(f"skein: {printable}", flush=True)
    try:
        p = subprocess.Popen([str(a) for a in args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             text=True, errors="replace")
    except FileNotFoundError:
        raise ExecError(f"skein: {what}: {args[0]} is not installed or not on PATH (Debian: "
                        "apt-get install cmake, or scripts/setup.sh)") from None
    lines = []
    for line in p.stdout:
        sys.stdout.write(line)
        lines.append(line.rstrip("\n"))
    rc = p.wait()
    sys.stdout.flush()
    if rc != 0:
        # from the first error on (CMake's message follows its "CMake Error at" line; a
        # compiler's context follows its "error:" line), else the last lines
        first = next((i for i, ln in enumerate(lines) if re.search(r"CMake Error|error:|Error ", ln)),
                     max(0, len(lines) - 25))
        shown = lines[first:first + 25]
        raise ExecError(f"skein: {what} failed (exit {rc}): {printable}\n" + "\n".join(shown))


def configure_or_check(build_dir):
    """Configures a new build folder, or checks that an existing one is of this source tree."""
    cmake = os.environ.get("CMAKE", "cmake")
    cache_file = build_dir / "CMakeCache.txt"
    if cache_file.exists():
        cache = cache_file.read_text(errors="replace")
        home = cache_value(cache, "CMAKE_HOME_DIRECTORY")
        if home is None or Path(home).resolve() != ROOT:
            raise SetupError(
                f"skein: {cache_file}: configured for the source tree {home}, not {ROOT} "
                "(SKEIN_WHEEL_BUILD_DIR must be a build folder of the tree being packed; "
                "`python3 -m build` without --wheel builds from an unpacked sdist elsewhere: "
                "use `python3 -m build --wheel` to reuse a build folder)")
        if cache_value(cache, "SKEIN_PYTHON_PACKAGE") != "ON":
            raise SetupError(
                f"skein: {cache_file}: SKEIN_PYTHON_PACKAGE is "
                f"{cache_value(cache, 'SKEIN_PYTHON_PACKAGE')}: that build does not build the Python "
                "package (needs pybind11-dev and python3-dev; its configure line says why)")
        return cmake
    # (setuptools' scratch folder, made below before any command runs, does not count)
    if build_dir.exists() and any(p.name != "setuptools" for p in build_dir.iterdir()):
        raise SetupError(f"skein: SKEIN_WHEEL_BUILD_DIR {build_dir}: neither empty nor a configured "
                         "CMake build folder (no CMakeCache.txt); name an empty or a configured one")
    args = [cmake, "-S", ROOT, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release",
            f"-DPython3_EXECUTABLE={sys.executable}", "-DSKEIN_WITH_PYTHON=ON",
            "-DSKEIN_BUILD_TESTS=OFF", "-DSKEIN_BUILD_BENCH=OFF",
            *shlex.split(os.environ.get("SKEIN_WHEEL_CMAKE_ARGS", ""))]
    run(args, "configuring CMake")
    cache = cache_file.read_text(errors="replace")
    if cache_value(cache, "SKEIN_PYTHON_PACKAGE") != "ON":
        raise SetupError(f"skein: CMake in {build_dir} found no pybind11 or no headers for "
                         f"{sys.executable} (Debian: apt-get install pybind11-dev python3-dev); the "
                         "Python package is not built, so there is no wheel")
    return cmake


def build_targets(build_dir):
    """The extension and the tool, built (or brought up to date) in build_dir; their paths."""
    cmake = configure_or_check(build_dir)
    jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or os.environ.get("SKEIN_JOBS") or str(os.cpu_count() or 1)
    run([cmake, "--build", build_dir, "-j", jobs, "--target", *TARGETS], "building " + " ".join(TARGETS))
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    ext = build_dir / "python" / "skein" / f"_skein{suffix}"
    if not ext.is_file():
        built = sorted(p.name for p in (build_dir / "python" / "skein").glob("_skein*.so"))
        raise SetupError(f"skein: {ext} was not built (the build folder has {built or 'none'}): "
                         f"{build_dir} was configured for another Python than {sys.executable}; "
                         "configure it with -DPython3_EXECUTABLE=... or use another SKEIN_WHEEL_BUILD_DIR")
    tool = build_dir / "app" / "skein"
    if not tool.is_file():
        raise SetupError(f"skein: {tool}: the `skein` tool was not built")
    return ext, tool


INSTALLATION_PY = '''\
# Written by setup.py: the package as installed from its wheel. Its scenarios, meshes and `skein`
# tool are its own copies, next to this file.
import os as _os

_here = _os.path.dirname(_os.path.abspath(__file__))
KIND = "wheel"
SCENARIOS_DIR = _os.path.join(_here, "data", "scenarios")
ASSETS_DIR = _os.path.join(_here, "data", "assets")
SKEIN_EXECUTABLE = _os.path.join(_here, "bin", "skein")
'''


class BuildPyWithCMake(build_py):
    """build_py, then the CMake-built extension and tool, the data and _installation.py."""

    def run(self):
        super().run()
        ext, tool = build_targets(cmake_build_dir())
        pkg = Path(self.build_lib) / "skein"
        pkg.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ext, pkg / ext.name)
        (pkg / "bin").mkdir(exist_ok=True)
        shutil.copy2(tool, pkg / "bin" / "skein")  # copy2 keeps the executable bit
        for name in ("scenarios", "assets"):
            dest = pkg / "data" / name
            if dest.exists():
                shutil.rmtree(dest)
            shutil.copytree(ROOT / name, dest, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        (pkg / "_installation.py").write_text(INSTALLATION_PY)


class SdistOfTrackedFiles(sdist):
    """The sdist is every file git tracks: CMake needs the whole tree (the tests' CMakeLists
    too) to configure, and a list kept by hand would go stale."""

    def make_distribution(self):
        try:
            out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z"], capture_output=True,
                                 text=True, check=True).stdout
        except (OSError, subprocess.CalledProcessError) as e:
            raise SetupError(f"skein: an sdist is made from a git checkout (git ls-files in {ROOT} "
                             f"failed: {e})") from None
        self.filelist.extend(f for f in out.split("\0") if f and (ROOT / f).is_file())
        self.filelist.sort()
        self.filelist.remove_duplicates()
        super().make_distribution()


class BinaryDistribution(Distribution):
    """The wheel holds compiled code: tagged for this Python and platform, installed to platlib."""

    def has_ext_modules(self):
        return True


# setuptools' own scratch folders (build/lib..., bdist..., skein.egg-info) go inside the CMake
# build folder, not the source tree: `build/` is CMake's there, and nothing is left to track
_scratch = cmake_build_dir() / "setuptools"
_scratch.mkdir(parents=True, exist_ok=True)

setup(
    version=project_version(),
    packages=["skein"],
    package_dir={"skein": "python/skein"},
    distclass=BinaryDistribution,
    cmdclass={"build_py": BuildPyWithCMake, "sdist": SdistOfTrackedFiles},
    options={"build": {"build_base": str(_scratch / "build")},
             "egg_info": {"egg_base": str(_scratch)}},
    zip_safe=False,
)
