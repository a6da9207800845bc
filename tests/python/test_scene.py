"""lamina.Scene: the same validation as the command line, and errors that name the field."""
import re

import pytest

import lamina
from conftest import SCENES, SOURCE_DIR, lamina_cli

BAD = SOURCE_DIR / "tests" / "scenes" / "bad"


def bad_scene_table():
    """The rows of tests/scene/bad_scenes_test.cpp: (name, exit code, locator)."""
    text = (SOURCE_DIR / "tests" / "scene" / "bad_scenes_test.cpp").read_text()
    codes = {"kInvalid": 65, "kMissing": 66}
    return [(name, codes[code], locator) for name, code, locator in
            re.findall(r'\{"(\w+)", (kInvalid|kMissing), "([^"]*)"\}', text)]


def test_the_table_of_bad_scenes_is_read_whole():
    rows = bad_scene_table()
    assert len(rows) == len(list(BAD.glob("*.json")))
    assert len(rows) >= 25


@pytest.mark.parametrize("name,exit_code,locator", bad_scene_table())
def test_a_bad_scene_raises_its_exit_code_class_and_field(name, exit_code, locator):
    path = BAD / f"{name}.json"
    with pytest.raises(lamina.Error) as caught:
        lamina.Scene(path)
    e = caught.value
    assert e.exit_code == exit_code
    assert isinstance(e, lamina.SceneError if exit_code == 65 else lamina.MissingInputError)
    assert e.kind == ("invalid_scene" if exit_code == 65 else "missing_input")
    # The locator is a JSON pointer, LINE:COLUMN, or both.
    match = re.fullmatch(r"(?:(\d+):(\d+))?:?(/.*)?", locator)
    line, column, pointer = match.groups()
    assert e.pointer == pointer
    assert e.line == (int(line) if line else None)
    assert e.column == (int(column) if column else None)
    assert e.where == (str(path) + (":" + locator if locator else ""))
    assert str(e).startswith(e.where)


def test_a_dict_is_checked_like_a_file_and_the_error_names_the_field():
    bad = {"version": 1, "materials": {"p": {"density": "heavy"}}, "sheet": {"size": [1, 1]}}
    with pytest.raises(lamina.SceneError) as caught:
        lamina.Scene(bad)
    e = caught.value
    assert isinstance(e, ValueError)
    assert (e.exit_code, e.kind, e.pointer) == (65, "invalid_scene", "/materials/p/density")
    assert '"heavy"' in str(e) and "expected" in str(e)


def test_a_scene_from_a_dict_equals_the_scene_from_its_file():
    from_file = lamina.Scene(SCENES / "small_tear.json")
    again = lamina.Scene(from_file.to_dict(), directory=from_file.directory)
    assert again.to_json() == from_file.to_json()
    assert (again.name, again.frames, again.substeps, again.num_handles) == ("small_tear", 4, 5, 2)
    assert again.dt == pytest.approx(1 / 150, rel=1e-15)


def test_the_resolved_scene_is_what_lamina_validate_prints():
    scene = lamina.Scene(SCENES / "small_tear.json", set=["mesh.max_edge=0.03", "seed=9"])
    printed = lamina_cli("validate", SCENES / "small_tear.json", "--set", "mesh.max_edge=0.03",
                         "--set", "seed=9").stdout
    assert scene.to_json() + "\n" == printed
    assert scene.to_dict()["mesh"]["max_edge"] == 0.03 and scene.seed == 9


def test_overrides_apply_to_a_scene_too():
    base = lamina.Scene(SCENES / "small_tear.json")
    changed = lamina.Scene(base, set=["time.frames=7"])
    assert (base.frames, changed.frames) == (4, 7)


def test_a_bad_override_is_a_usage_error():
    with pytest.raises(lamina.UsageError) as caught:
        lamina.Scene(SCENES / "small_tear.json", set=["mesh.max_egde=0.03"])
    assert caught.value.exit_code == 2 and "max_egde" in str(caught.value)


def test_a_missing_file_is_missing_input_and_a_file_not_found_error():
    with pytest.raises(FileNotFoundError) as caught:
        lamina.Scene(SCENES / "no_such_scene.json")
    assert isinstance(caught.value, lamina.MissingInputError) and caught.value.exit_code == 66


def test_values_that_are_not_json_are_refused_with_their_place():
    scene = lamina.Scene(SCENES / "small_tear.json").to_dict()
    scene["materials"]["paper"]["toughness"] = {1, 2}
    with pytest.raises(lamina.UsageError) as caught:
        lamina.Scene(scene)
    assert "/materials/paper/toughness" in str(caught.value) and "set" in str(caught.value)
    with pytest.raises(lamina.UsageError):
        lamina.Scene(42)


def test_numpy_values_are_taken_as_numbers():
    import numpy as np
    scene = lamina.Scene(SCENES / "small_tear.json").to_dict()
    del scene["sheet"]["outline"]
    scene["sheet"]["size"] = np.array([0.1, 0.1], dtype=np.float32)
    scene["time"]["frames"] = np.int64(3)
    resolved = lamina.Scene(scene, directory=SCENES)
    assert resolved.frames == 3
    assert resolved.to_dict()["sheet"]["outline"][2] == pytest.approx([0.1, 0.1], rel=1e-7)


def test_the_schema_lists_the_scene_fields():
    schema = lamina.schema()
    keys = [f["key"] for f in schema["fields"]]
    assert {"version", "materials", "sheet", "handles", "time"} <= set(keys)
