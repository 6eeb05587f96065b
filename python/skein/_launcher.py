"""The `skein` console script of the wheel: runs the package's own copy of the C++ tool.

The wheel carries the binary (skein/bin/skein); this replaces the Python process with it, so
its arguments, output, signals and exit code are the tool's own. It points the tool at the
package's meshes (SKEIN_ASSETS_DIR) and `skein plot` at this interpreter (SKEIN_PYTHON) and
this package (SKEIN_PYTHON_PACKAGE_DIR), unless they are set already.
"""

import os
import sys

from . import _installation


def _problem(exe):
    if not os.path.lexists(exe):
        return "does not exist"
    if not os.path.isfile(exe):
        return "is not a file"
    if not os.access(exe, os.X_OK):
        return "is not executable"
    return None


def main(argv=None):
    """Runs the bundled `skein` with argv (default: sys.argv[1:]). Returns only when it cannot be
    started: 3 (an internal error: the installation is broken), with one line naming the path."""
    args = sys.argv[1:] if argv is None else [str(a) for a in argv]
    exe = _installation.SKEIN_EXECUTABLE
    problem = _problem(exe)
    if problem:
        sys.stderr.write(f"skein: internal error: the skein tool of this package, {exe}, {problem} "
                         f"(this skein is a {_installation.KIND}; reinstall it, e.g. "
                         "pip install --force-reinstall skein-*.whl)\n")
        return 3
    env = dict(os.environ)
    # an empty value counts as unset, as the tool itself reads these
    defaults = {
        "SKEIN_ASSETS_DIR": _installation.ASSETS_DIR,
        "SKEIN_PYTHON": sys.executable,
        "SKEIN_PYTHON_PACKAGE_DIR": os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
    }
    for key, value in defaults.items():
        if not env.get(key):
            env[key] = value
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        os.execve(exe, [exe, *args], env)
    except OSError as e:
        sys.stderr.write(f"skein: internal error: cannot run the skein tool of this package, {exe}: "
                         f"{e.strerror}\n")
        return 3
    return 3  # not reached: execve returns only by raising


if __name__ == "__main__":
    sys.exit(main())
