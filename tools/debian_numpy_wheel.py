#!/usr/bin/env python3
"""Packs Debian's numpy (python3-numpy) as a wheel, for a venv on a machine without PyPI.

    /usr/bin/python3 tools/debian_numpy_wheel.py WHEELHOUSE
    python3 -m venv v && v/bin/pip install --no-index --find-links WHEELHOUSE dist/skein-*.whl

A venv made without --system-site-packages cannot see Debian's numpy, and pip cannot fetch one
where PyPI is out of reach (this project's machines and CI). This repacks the very files
python3-numpy installed into /usr/lib/python3/dist-packages (numpy/ and the metadata of its
numpy-X.Y.Z.egg-info) as numpy-X.Y.Z+debian-<tag>.whl: the same numpy the build tree runs with,
linked to the same Debian BLAS/LAPACK, so it installs only on this distribution, like the skein
wheel itself. The local version "+debian" says where it came from; the WHEEL file names the
Debian package version. With network, leave this out: pip takes numpy from PyPI.

Exit 2 with one line when numpy is not Debian's or its files are not where dpkg put them.
"""

import base64
import csv
import hashlib
import io
import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path


def fail(msg):
    sys.stderr.write(f"debian_numpy_wheel: error: {msg}\n")
    sys.exit(2)


def debian_numpy():
    """numpy's package folder, its .egg-info folder and the Debian package version."""
    try:
        import numpy
    except ImportError:
        fail(f"{sys.executable} cannot import numpy (Debian: apt-get install python3-numpy)")
    pkg = Path(numpy.__file__).resolve().parent
    site = pkg.parent
    infos = sorted(site.glob("numpy-*.egg-info"))
    if len(infos) != 1 or not (infos[0] / "PKG-INFO").is_file():
        fail(f"{site}: expected one numpy-*.egg-info with PKG-INFO next to {pkg} (is this Debian's "
             f"python3-numpy? found {[p.name for p in infos]})")
    try:
        deb = subprocess.run(["dpkg-query", "-S", str(pkg / "__init__.py")], capture_output=True,
                             text=True, check=True).stdout.split(":")[0]
        version = subprocess.run(["dpkg-query", "-W", "-f=${Version}", deb], capture_output=True,
                                 text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        fail(f"{pkg}: not installed by a Debian package (dpkg-query: {e}); this tool packs Debian's "
             "numpy only")
    return pkg, infos[0], deb, version


def record_hash(data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"sha256={digest}"


def main(argv):
    if len(argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    out_dir = Path(argv[1])
    pkg, egg_info, deb, deb_version = debian_numpy()
    meta = (egg_info / "PKG-INFO").read_text()
    upstream = next((ln.split(":", 1)[1].strip() for ln in meta.splitlines()
                     if ln.startswith("Version:")), None)
    if not upstream:
        fail(f"{egg_info / 'PKG-INFO'}: no Version: field")
    version = f"{upstream}+debian"
    meta = "".join(f"Version: {version}\n" if ln.startswith("Version:") else ln + "\n"
                   for ln in meta.splitlines())
    impl = f"cp{sys.version_info[0]}{sys.version_info[1]}"
    plat = sysconfig.get_platform().replace("-", "_").replace(".", "_")
    tag = f"{impl}-{impl}-{plat}"
    dist_info = f"numpy-{version}.dist-info"
    wheel_meta = (f"Wheel-Version: 1.0\nGenerator: skein tools/debian_numpy_wheel.py (from {deb} "
                  f"{deb_version})\nRoot-Is-Purelib: false\nTag: {tag}\n")

    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"numpy-{version}-{tag}.whl"
    records = []
    tmp = target.with_suffix(".whl.part")
    # level 1: the wheel is made for one install on this machine; size matters less than time
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as z:
        def add(name, data, mode=0o644):
            info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
            info.external_attr = (0o100000 | mode) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, data)
            records.append((name, record_hash(data), str(len(data))))

        for root, dirs, files in os.walk(pkg):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__")
            for f in sorted(files):
                path = Path(root) / f
                if path.suffix == ".pyc":
                    continue
                name = path.relative_to(pkg.parent).as_posix()
                add(name, path.read_bytes(), path.stat().st_mode & 0o777)
        add(f"{dist_info}/METADATA", meta.encode())
        add(f"{dist_info}/WHEEL", wheel_meta.encode())
        for extra in ("top_level.txt", "entry_points.txt"):
            if (egg_info / extra).is_file():
                add(f"{dist_info}/{extra}", (egg_info / extra).read_bytes())
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerows(records)
        w.writerow((f"{dist_info}/RECORD", "", ""))
        add(f"{dist_info}/RECORD", buf.getvalue().encode())
    tmp.replace(target)
    print(target)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
