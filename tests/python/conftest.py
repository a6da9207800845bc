"""What the Python tests share: the module, the lamina binary, the test scenes and a fresh
folder per test. ctest sets PYTHONPATH to the build's python/ folder and LAMINA_BINARY,
LAMINA_SOURCE_DIR and LAMINA_TEST_TMP (tests/CMakeLists.txt)."""
import json
import os
import pathlib
import shutil
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("LAMINA_SOURCE_DIR",
                                         pathlib.Path(__file__).resolve().parents[2]))
SCENES = pathlib.Path(__file__).resolve().parent / "scenes"
BINARY = os.environ.get("LAMINA_BINARY", str(SOURCE_DIR / "build" / "release" / "lamina"))
TMP = pathlib.Path(os.environ.get("LAMINA_TEST_TMP", SOURCE_DIR / "build" / "test-tmp" / "python"))


@pytest.fixture
def fresh_dir(request):
    """An empty folder named after the test, kept after it for a look."""
    path = TMP / request.node.name
    shutil.rmtree(path, ignore_errors=True)
    path.mkdir(parents=True)
    return path


def lamina_cli(*args, cwd=None, check=True):
    """Runs the lamina binary; returns the completed process (stderr as text)."""
    proc = subprocess.run([BINARY, *map(str, args)], cwd=cwd, capture_output=True, text=True,
                          timeout=300)
    if check and proc.returncode != 0:
        raise AssertionError(f"lamina {' '.join(map(str, args))} exited {proc.returncode}:\n"
                             f"{proc.stderr}")
    return proc


def untimed_stats(run):
    """stats.jsonl without the timings (keys ending in _ms)."""
    lines = (pathlib.Path(run) / "stats.jsonl").read_text().splitlines()
    return [{k: v for k, v in json.loads(line).items() if not k.endswith("_ms")}
            for line in lines]


def run_files(run, checkpoints=True):
    """Every file of a run folder that must match byte for byte between two runs of the
    same scene by the same build: frames, material meshes, checkpoints, the resolved scene."""
    run = pathlib.Path(run)
    patterns = ("frames/*", "material/*") + (("checkpoints/*",) if checkpoints else ())
    names = [p.relative_to(run) for pattern in patterns for p in run.glob(pattern)]
    names.append(pathlib.Path("scene.resolved.json"))
    return sorted(names)


def without_scene_hash(checkpoint):
    """A checkpoint's bytes without the scene hash it names and the checksum over it:
    "LAMINACK", u32 format, u64 size, then the payload's strings (u64 length, bytes), the
    lamina version first and the scene hash second (io/checkpoint.cpp)."""
    at = 20
    version = int.from_bytes(checkpoint[at:at + 8], "little")
    at += 8 + version
    size = int.from_bytes(checkpoint[at:at + 8], "little")
    return checkpoint[:at] + checkpoint[at + 8 + size:-8]


def assert_same_run(a, b, scene_hashes=True, same_checkpoints=True):
    """Two run folders hold the same frames, meshes, checkpoints and stats (DESIGN §6.3).
    With scene_hashes=False the checkpoints are compared without the scene hash they name
    (a run steered from Python names in each its scene as it stood then); with
    same_checkpoints=False only the checkpoints both have are (an interrupted run has one
    more, at the frame it stopped)."""
    a, b = pathlib.Path(a), pathlib.Path(b)
    assert run_files(a, same_checkpoints) == run_files(b, same_checkpoints)
    names = run_files(a, same_checkpoints)
    if not same_checkpoints:
        names += sorted({p.relative_to(a) for p in a.glob("checkpoints/*")} &
                        {p.relative_to(b) for p in b.glob("checkpoints/*")})
        assert any(n.suffix == ".ckpt" for n in names)

    def body(path):
        data = path.read_bytes()
        return data if scene_hashes or path.suffix != ".ckpt" else without_scene_hash(data)
    differ = [str(n) for n in names if body(a / n) != body(b / n)]
    assert differ == []
    assert untimed_stats(a) == untimed_stats(b)
