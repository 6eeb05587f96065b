"""ctest `python_wheel` (label `wheel`): the wheel, installed the way a user installs it, runs
examples/case3_both_ways.py with the build tree's trajectory hashes (docs/python.md, "Installing
as a wheel").

    python3 tests/python/wheel_test.py --build-dir build     # from the repository root

1. packs Debian's numpy as a wheel (tools/debian_numpy_wheel.py): the venv's only dependency,
   offline;
2. builds the skein wheel with `python3 -m build --wheel --no-isolation`, reusing the build
   folder (SKEIN_WHEEL_BUILD_DIR: nothing is compiled again when it is up to date), and checks
   what it holds;
3. makes a venv without system site packages, pip-installs the wheel from the local wheelhouse
   only (--no-index), and checks that numpy and skein resolve inside the venv, that no system,
   user, source or build folder is on its sys.path, and that the shared libraries of the
   extension and the tool resolve to none of the build tree (ldd, RPATH);
4. runs the examples (case3_both_ways.py, pd_case1.py) from a folder outside the repository,
   in an environment without PYTHONPATH or SKEIN_* variables and with the repository (source
   and build tree) hidden under an empty tmpfs in a mount namespace of its own (as root: as on
   a fresh machine), and the same examples in the build tree (PYTHONPATH=build/python), two at
   a time; their outputs (case 3: the table with every variant's trajectory hash; pd_case1: its
   table but for the speed column) must be equal;
5. runs the `skein` entry point, the repository hidden too: --version, `check` of a packaged
   scenario, and a bad file's exit code 2 passed through; a missing mesh is looked for in the
   package's assets (there and in Scenario.load), never in the source tree.

Each step's wall time is printed. Everything is written to a temporary folder, removed after a
pass (kept after a failure, and its path printed).
"""

import argparse
import concurrent.futures
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

SOURCE = Path(__file__).resolve().parents[2]
SKEIN_VARIABLES = ("PYTHONPATH", "PYTHONHOME", "PYTHONSTARTUP", "PYTHONUSERBASE", "VIRTUAL_ENV")


class Failure(Exception):
    pass


def check(cond, msg):
    if not cond:
        raise Failure(msg)


def clean_env(extra_path=None):
    """The environment of a user's shell: none of the variables that would let the build tree
    or the system's packages in."""
    env = {k: v for k, v in os.environ.items()
           if k not in SKEIN_VARIABLES and not k.startswith("SKEIN_")}
    env["PATH"] = os.pathsep.join(([str(extra_path)] if extra_path else []) + ["/usr/bin", "/bin"])
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def sh(args, *, cwd, env, what, timeout=600):
    r = subprocess.run([str(a) for a in args], cwd=cwd, env=env, capture_output=True, text=True,
                       timeout=timeout)
    if r.returncode != 0:
        raise Failure(f"{what}: {' '.join(map(str, args))} exited {r.returncode}\n"
                      f"--- stdout\n{r.stdout[-4000:]}\n--- stderr\n{r.stderr[-4000:]}")
    return r


class Steps:
    def __init__(self):
        self.t0 = time.perf_counter()
        self.last = self.t0

    def done(self, what):
        now = time.perf_counter()
        print(f"[wheel] {what}: {now - self.last:.1f} s", flush=True)
        self.last = now


def check_wheel_contents(whl, version):
    with zipfile.ZipFile(whl) as z:
        names = set(z.namelist())
        infos = {i.filename: i for i in z.infolist()}
        dist_info = f"skein-{version}.dist-info"
        metadata = z.read(f"{dist_info}/METADATA").decode()
        entry_points = z.read(f"{dist_info}/entry_points.txt").decode()
        installation = z.read("skein/_installation.py").decode()
    for need in ("skein/__init__.py", "skein/scenarios.py", "skein/_launcher.py", "skein/plot.py",
                 "skein/bin/skein", "skein/data/scenarios/case3.yaml",
                 "skein/data/assets/obstacles/triangle_prism.obj", "skein/data/assets/gate.obj"):
        check(need in names, f"{whl.name}: has no {need}")
    ext = [n for n in names if re.fullmatch(r"skein/_skein\.cpython-[^/]*\.so", n)]
    check(len(ext) == 1, f"{whl.name}: expected one extension skein/_skein.cpython-*.so, has {ext}")
    mode = infos["skein/bin/skein"].external_attr >> 16
    check(mode & 0o111, f"{whl.name}: skein/bin/skein is not executable (mode {oct(mode)})")
    # every scenario file of the repository (subfolders too: scenarios/crazyswarm2/), and nothing
    # else, is packaged
    prefix = "skein/data/scenarios/"
    packaged = sorted(n[len(prefix):] for n in names if n.startswith(prefix) and not n.endswith("/"))
    repo = sorted(str(p.relative_to(SOURCE / "scenarios")) for p in (SOURCE / "scenarios").rglob("*")
                  if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc")
    check(packaged == repo, f"{whl.name}: scenarios {packaged}, the repository has {repo}")
    requires = [ln for ln in metadata.splitlines() if ln.startswith("Requires-Dist:")]
    check(requires == ["Requires-Dist: numpy"], f"{whl.name}: run-time dependencies {requires}, "
          "expected numpy alone")
    check(re.search(r"^skein\s*=\s*skein\._launcher:main$", entry_points, re.M),
          f"{whl.name}: no console script skein = skein._launcher:main in {entry_points!r}")
    check('KIND = "wheel"' in installation and str(SOURCE) not in installation,
          f"{whl.name}: skein/_installation.py is not the wheel's own: {installation!r}")
    return ext[0]


INTROSPECT = r"""
import json, os, site, sys, sysconfig
import numpy, skein, skein._skein
# where a mesh is looked for: the refusal of one that is not there names the folders tried
try:
    skein.Scenario.load(skein.scenarios.path("case1"), overrides={"obstacles.triangle.mesh": "nope.obj"})
    missing_mesh = None
except skein.InputError as e:
    missing_mesh = str(e)
print(json.dumps({
    "prefix": sys.prefix, "base_prefix": sys.base_prefix, "path": sys.path,
    "user_site_enabled": bool(site.ENABLE_USER_SITE),
    "site_packages": site.getsitepackages(), "purelib": sysconfig.get_paths()["purelib"],
    "no_site_flag": sys.flags.no_site, "no_user_site_flag": sys.flags.no_user_site,
    "numpy": numpy.__file__, "skein": skein.__file__, "extension": skein._skein.__file__,
    "version": skein.__version__,
    "case3": str(skein.scenarios.path("case3")), "assets": str(skein.scenarios.assets_dir()),
    "names": skein.scenarios.names(),
    "missing_mesh": missing_mesh,
}))
"""


def check_isolation(info, venv, forbidden):
    venv = str(venv.resolve())
    for key in ("numpy", "skein", "extension", "case3", "assets"):
        check(os.path.realpath(info[key]).startswith(venv + os.sep),
              f"in the venv, {key} resolves to {info[key]}, not inside {venv}")
    check(info["prefix"] != info["base_prefix"], f"not a venv: sys.prefix {info['prefix']}")
    check(not info["user_site_enabled"], "the venv reads the user's site folder (a skein.pth there "
          "would point at a build tree)")
    for p in info["site_packages"]:
        check((p + os.sep).startswith(venv + os.sep), f"site.getsitepackages() has {p}, outside the venv")
    for p in info["path"]:
        real = os.path.realpath(p) if p else p
        check("dist-packages" not in real, f"a system site folder is on the venv's sys.path: {p}")
        for f in forbidden:
            check(not (real + os.sep).startswith(str(f) + os.sep),
                  f"{p} (inside {f}) is on the venv's sys.path")
    check(Path(info["case3"]).name == "case3.yaml", f"skein.scenarios.path('case3') = {info['case3']}")
    check_mesh_lookup(info["missing_mesh"], info["assets"], "Scenario.load in the venv")


def check_mesh_lookup(message, assets, who):
    """A mesh named relative to the assets folder is looked for in the package's, never in the
    source tree it was built from (a fresh machine has none)."""
    tried = re.search(r"mesh file not found \(looked for ([^)]*)\)", message or "")
    check(tried, f"{who}: a missing mesh was not refused as one: {message!r}")
    places = tried.group(1).split(", ")
    check(places[-1] == os.path.join(assets, "nope.obj") and all(str(SOURCE) not in p for p in places),
          f"{who}: meshes looked for in {places}, not in the package's assets {assets}")


def check_linking(files, forbidden):
    for f in files:
        r = subprocess.run(["ldd", str(f)], capture_output=True, text=True)
        check(r.returncode == 0, f"ldd {f}: {r.stderr}")
        check("not found" not in r.stdout, f"{f}: a shared library is not found:\n{r.stdout}")
        d = subprocess.run(["readelf", "-d", str(f)], capture_output=True, text=True)
        check(d.returncode == 0, f"readelf -d {f}: {d.stderr}")
        for place in forbidden:
            check(str(place) not in r.stdout, f"{f} links a library in {place}:\n{r.stdout}")
            check(str(place) not in d.stdout, f"{f} has an RPATH/RUNPATH into {place}:\n{d.stdout}")


def hiding(folders):
    """A prefix that runs a command with these folders hidden under empty tmpfs mounts, in a
    mount namespace of its own (nothing changes outside it): the command sees the machine as a
    fresh one would, without the repository the wheel was built from. Needs root (CI is);
    elsewhere the prefix is empty and the test says so."""
    probe = subprocess.run(["unshare", "-m", "true"], capture_output=True, text=True)
    if probe.returncode != 0:
        # not root, or a container without CAP_SYS_ADMIN: the venv checks (sys.path, site folders,
        # where numpy and skein resolve) still run; only the hiding of the tree is lost, said here
        who = "root without mount namespaces" if os.geteuid() == 0 else "not root"
        print(f"[wheel] {who}: the repository stays visible to the installed package "
              f"({probe.stderr.strip()})", flush=True)
        return []
    script = 'for d in "$@"; do [ "$d" = -- ] && break; mount -t tmpfs tmpfs "$d" || exit 97; ' \
             'shift; done; shift; exec "$@"'
    # the deepest first: a build folder inside the source tree is mounted over before it
    # disappears under the source tree's mount
    ordered = sorted({str(f) for f in folders}, key=len, reverse=True)
    return ["unshare", "-m", "sh", "-c", script, "sh", *ordered, "--"]


def table(output):
    """The example's rows with their hashes: {variant: hash}."""
    rows = re.findall(r"^(\S+)\s.*\(seed \d+, hash ([0-9a-f]+)\)$", output, re.M)
    return dict(rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build-dir", required=True, type=Path, help="the configured, built build folder")
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    a = ap.parse_args()
    build = a.build_dir.resolve()
    py = sys.executable
    version = re.search(r"project\(\s*skein\s+VERSION\s+([0-9.]+)",
                        (SOURCE / "CMakeLists.txt").read_text()).group(1)
    work = Path(tempfile.mkdtemp(prefix="skein-wheel-test-"))
    check(not (str(work) + os.sep).startswith(str(SOURCE) + os.sep),
          f"the temporary folder {work} is inside the repository {SOURCE}: set TMPDIR elsewhere")
    steps = Steps()
    ok = False
    try:
        env = clean_env()
        # what the recipe needs of the interpreter the package was built for (Debian's python3
        # has it all once scripts/setup.sh ran; a pyenv python3 chosen by CMake has not)
        need = subprocess.run([py, "-c", "import build, setuptools, wheel, venv, ensurepip, numpy"],
                              capture_output=True, text=True)
        check(need.returncode == 0, f"{py} cannot run the recipe: {need.stderr.strip().splitlines()[-1:]} "
              "(Debian: python3-build python3-setuptools python3-wheel python3-venv python3-numpy, "
              "for /usr/bin/python3: configure with -DPython3_EXECUTABLE=/usr/bin/python3)")
        # 1. numpy for a venv without PyPI
        sh([py, SOURCE / "tools" / "debian_numpy_wheel.py", work / "wheelhouse"], cwd=work, env=env,
           what="packing Debian's numpy")
        steps.done("numpy wheelhouse (tools/debian_numpy_wheel.py)")

        # 2. the wheel, from the build folder as it is
        benv = dict(env, SKEIN_WHEEL_BUILD_DIR=str(build), CMAKE_BUILD_PARALLEL_LEVEL="2")
        sh([py, "-m", "build", "--wheel", "--no-isolation", "--outdir", work / "dist", SOURCE],
           cwd=SOURCE, env=benv, what="building the wheel")
        wheels = sorted((work / "dist").glob("skein-*.whl"))
        check(len(wheels) == 1, f"expected one skein wheel in {work / 'dist'}, found {wheels}")
        whl = wheels[0]
        check(whl.name.startswith(f"skein-{version}-cp"), f"{whl.name}: not skein {version} for CPython")
        check_wheel_contents(whl, version)
        steps.done(f"python3 -m build --wheel --no-isolation ({whl.name}, "
                   f"{whl.stat().st_size / 1e6:.1f} MB)")

        # 3. a fresh venv, no system site packages, installed from the wheelhouse alone
        venv = work / "venv"
        sh([py, "-m", "venv", venv], cwd=work, env=env, what="making the venv")
        cfg = (venv / "pyvenv.cfg").read_text()
        check(re.search(r"^include-system-site-packages\s*=\s*false$", cfg, re.M),
              f"{venv}/pyvenv.cfg: {cfg!r}")
        venv_env = clean_env(venv / "bin")
        sh([venv / "bin" / "pip", "install", "--no-index", "--find-links", work / "wheelhouse",
            "--disable-pip-version-check", whl], cwd=work, env=venv_env, what="pip install")
        steps.done("venv + pip install --no-index (numpy from the wheelhouse)")

        outside = work / "outside"
        outside.mkdir()
        vpy = venv / "bin" / "python"
        forbidden = [SOURCE, build]
        info = json.loads(sh([vpy, "-c", INTROSPECT], cwd=outside, env=venv_env,
                             what="importing skein in the venv").stdout)
        check_isolation(info, venv, forbidden)
        print(f"[wheel] in the venv: numpy {info['numpy']}, site packages {info['site_packages']}, "
              f"user site {'on' if info['user_site_enabled'] else 'off'}, sys.flags no_site "
              f"{info['no_site_flag']} no_user_site {info['no_user_site_flag']}", flush=True)
        check(info["version"] == version, f"skein.__version__ {info['version']}, expected {version}")
        check(info["names"] == sorted(p.stem for p in (SOURCE / "scenarios").glob("*.yaml")),
              f"skein.scenarios.names() = {info['names']}")
        pkg = Path(info["skein"]).parent
        check_linking([Path(info["extension"]), pkg / "bin" / "skein"], forbidden)
        steps.done("isolation (sys.path, numpy, user site) and linking (ldd, readelf -d)")

        # 4. the example, installed and in the build tree, side by side (2 cores)
        examples = ("case3_both_ways.py", "pd_case1.py")
        for name in examples:
            shutil.copy(SOURCE / "examples" / name, outside / name)
        tree_env = dict(clean_env(), PYTHONPATH=str(build / "python"))
        hidden = hiding(forbidden)
        if hidden:  # the hiding hides: the repository's top CMakeLists.txt is not there
            sh([*hidden, "sh", "-c", 'test ! -e "$0"', SOURCE / "CMakeLists.txt"], cwd=outside,
               env=venv_env, what="hiding the repository")
        with concurrent.futures.ThreadPoolExecutor(2) as pool:
            runs = {(name, where): pool.submit(sh, cmd, cwd=cwd, env=e, what=f"{name} ({where})")
                    for name in examples
                    for where, cmd, cwd, e in (
                        ("installed", [*hidden, vpy, outside / name], outside, venv_env),
                        ("build tree", [py, SOURCE / "examples" / name], SOURCE, tree_env))}
            out = {k: f.result().stdout for k, f in runs.items()}
        for (name, where), text in out.items():
            print(f"[wheel] {name}, {where}:\n{text}", end="")
        installed, tree = out["case3_both_ways.py", "installed"], out["case3_both_ways.py", "build tree"]
        hashes = table(installed)
        check(set(hashes) == {"robust", "nominal"} and all(hashes.values()),
              f"the installed example's table has no hash per variant: {hashes}")
        check(installed == tree, "case3_both_ways.py: the installed package's output differs from "
              "the build tree's")
        # pd_case1.py prints no hash; its rows are equal but for the speed (x real time) column
        pd = [re.sub(r"\s+\d+x$", "", out["pd_case1.py", w], flags=re.M) for w in ("installed", "build tree")]
        check("Python PD" in pd[0] and pd[0] == pd[1], "pd_case1.py: the installed package's output "
              "differs from the build tree's (speeds aside)")
        steps.done(f"the examples, installed and build tree: equal (case 3 {hashes}; pd_case1)")

        # 5. the console script: the bundled tool, its exit codes passed through
        skein = venv / "bin" / "skein"
        got = sh([*hidden, skein, "--version"], cwd=outside, env=venv_env, what="skein --version").stdout
        ref = sh([build / "app" / "skein", "--version"], cwd=outside, env=env,
                 what="build/app/skein --version").stdout
        check(got == ref and got.strip() == f"skein {version}", f"skein --version: {got!r}, build "
              f"tree {ref!r}")
        r = sh([*hidden, skein, "check", info["case3"]], cwd=outside, env=venv_env, what="skein check (packaged)")
        check("robust" in r.stdout and "nominal" in r.stdout,
              f"skein check {info['case3']} does not list the variants:\n{r.stdout}")
        mesh = subprocess.run([*hidden, skein, "check", info["case3"].replace("case3", "case1"), "--set",
                               "obstacles.triangle.mesh=nope.obj"], cwd=outside, env=venv_env,
                              capture_output=True, text=True)
        check(mesh.returncode == 2, f"skein check with a missing mesh: exit {mesh.returncode}")
        check_mesh_lookup(mesh.stderr, info["assets"], "the skein console script")
        bad = subprocess.run([*hidden, skein, "check", "nope.yaml"], cwd=outside, env=venv_env,
                             capture_output=True, text=True)
        check(bad.returncode == 2 and "nope.yaml: file not found" in bad.stderr,
              f"skein check nope.yaml: exit {bad.returncode}, {bad.stderr!r} (expected 2)")
        steps.done("skein --version, skein check (packaged case3), exit code 2 passed through")
        ok = True
    except Failure as e:
        print(f"[wheel] FAILED: {e}", flush=True)
    finally:
        total = time.perf_counter() - steps.t0
        if ok and not a.keep:
            shutil.rmtree(work, ignore_errors=True)
        else:
            print(f"[wheel] the files are in {work}")
        print(f"[wheel] total {total:.1f} s")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
