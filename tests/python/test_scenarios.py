"""skein.scenarios: the packaged scenario files by name (docs/python.md, "Installing as a wheel").
In the build tree they are the repository's scenarios/ and the meshes its assets/."""

import pytest

import skein
from conftest import REPO


def test_names_are_the_repositorys_scenario_files():
    names = skein.scenarios.names()
    assert names == sorted(p.stem for p in (REPO / "scenarios").glob("*.yaml"))
    assert "case3" in names and "fleet100" in names


def test_path_of_a_name_is_its_file_and_loads():
    p = skein.scenarios.path("case3")
    assert p == REPO / "scenarios" / "case3.yaml" and p.is_file()
    sc = skein.Scenario.load(p, variant="nominal")
    assert sc.name == skein.Scenario.load("scenarios/case3.yaml").name
    assert sc.variant == "nominal" and set(sc.variants) == {"robust", "nominal"}


def test_meshes_resolve_in_the_assets_folder():
    # case 1's triangle is named relative to assets/ (mesh: obstacles/triangle_prism.obj)
    assert skein.scenarios.assets_dir() == REPO / "assets"
    assert "mesh: obstacles/" in skein.scenarios.path("case1").read_text()
    sc = skein.Scenario.load(skein.scenarios.path("case1"))
    assert sc.obstacles == ["triangle"]


def test_an_unknown_name_lists_the_names():
    with pytest.raises(skein.InputError) as e:
        skein.scenarios.path("nope")
    msg = str(e.value)
    assert msg.startswith("skein.scenarios.path: no scenario named 'nope'; the scenarios are ")
    for name in skein.scenarios.names():
        assert name in msg
    assert str(REPO / "scenarios") in msg


def test_a_file_name_is_told_to_drop_its_extension():
    with pytest.raises(skein.InputError, match=r"give the name without '\.yaml': 'case3'"):
        skein.scenarios.path("case3.yaml")


@pytest.mark.parametrize("bad", [3, None, b"case3"])
def test_a_name_that_is_not_a_string_is_a_type_error(bad):
    with pytest.raises(TypeError, match="name must be a string such as 'case3', got"):
        skein.scenarios.path(bad)


def test_an_explicit_assets_dir_is_used(tmp_path):
    # the default is assets_dir(); a folder given instead is where a mesh is looked for
    with pytest.raises(skein.InputError, match=str(tmp_path / "obstacles" / "triangle_prism.obj")):
        skein.Scenario.load(skein.scenarios.path("case1"), assets_dir=tmp_path)
