"""The scenario files that come with the package, by name.

    import skein
    sc = skein.Scenario.load(skein.scenarios.path("case3"), variant="robust")
    skein.scenarios.names()            # ['case1', 'case2', ..., 'gate']

In a wheel these are the package's own copies (skein/data/scenarios/, the meshes they name in
skein/data/assets/); in a build tree (PYTHONPATH=build/python) they are the repository's
scenarios/ and assets/, so an edit there is seen at once. docs/python.md, "Installing as a wheel".
"""

import os as _os
import pathlib as _pathlib

from . import _installation
from ._skein import InputError

__all__ = ["path", "names", "directory", "assets_dir"]


def directory():
    """The folder that holds the scenario files (a pathlib.Path)."""
    return _pathlib.Path(_installation.SCENARIOS_DIR)


def assets_dir():
    """The folder the scenarios' meshes are named relative to (`mesh: obstacles/cube.obj`);
    Scenario.load and the `skein` command look there unless SKEIN_ASSETS_DIR says otherwise."""
    return _pathlib.Path(_installation.ASSETS_DIR)


def names():
    """The names of the scenario files, sorted: what path() accepts."""
    folder = directory()
    if not folder.is_dir():
        # the package is broken (a wheel without its data, a build tree whose source moved)
        raise FileNotFoundError(f"skein.scenarios: the scenario folder {folder} does not exist "
                                f"(this skein is a {_installation.KIND}; reinstall or rebuild it)")
    return sorted(p.stem for p in folder.glob("*.yaml") if p.is_file())


def path(name):
    """The path of the scenario file called `name` ("case3" -> .../scenarios/case3.yaml).

    Raises InputError (a ValueError) listing the names there are when there is no such file."""
    if not isinstance(name, str):
        raise TypeError(f"skein.scenarios.path: name must be a string such as 'case3', got "
                        f"{type(name).__name__} {name!r}")
    known = names()
    if name in known:
        return directory() / f"{name}.yaml"
    hint = ""
    stem, ext = _os.path.splitext(name)
    if ext in (".yaml", ".yml") and stem in known:
        hint = f" (give the name without '{ext}': '{stem}')"
    raise InputError(f"skein.scenarios.path: no scenario named {name!r}{hint}; the scenarios are "
                     f"{', '.join(known)} (in {directory()})")
