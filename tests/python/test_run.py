"""lamina.Run: the run folder `lamina run` writes, byte for byte, from Python; steered runs
recorded as scenes; closing, resuming and the refusals of the command line."""
import json

import numpy as np
import pytest

import lamina
from conftest import SCENES, assert_same_run, lamina_cli, untimed_stats

SMALL = SCENES / "small_tear.json"
NOTCHES = SCENES / "two_notches.json"


def test_a_run_from_python_writes_the_bytes_the_command_line_writes(fresh_dir):
    cli, stepped, whole = fresh_dir / "cli", fresh_dir / "stepped", fresh_dir / "whole"
    lamina_cli("run", SMALL, "-o", cli, "--threads", "1", "--progress", "none")
    with lamina.Run(SMALL, stepped, threads=1) as run:
        frames = [run.advance_frame()["frame"] for _ in range(4)]
        assert frames == [1, 2, 3, 4] and run.closed
    outcome = lamina.run(SMALL, whole, threads=1)
    assert outcome == {"exit_code": 0, "frames_done": 4, "out": str(whole), "reason": ""}
    for folder in (stepped, whole):
        assert_same_run(cli, folder)
        a = json.loads((cli / "manifest.json").read_text())
        b = json.loads((folder / "manifest.json").read_text())
        # Only the command that ran differs.
        assert {k for k in a if a[k] != b[k]} == {"argv"}
        s, t = (json.loads((f / "summary.json").read_text()) for f in (cli, folder))
        assert {k for k in s if s[k] != t[k]} <= {"wall_s"} and t["status"] == "completed"
    assert json.loads((stepped / "manifest.json").read_text())["argv"][0].endswith("python3")


def steer_every_frame(run, grip, step, frames):
    for frame in range(frames):
        run.simulation.steer_handle(grip, translate=[step * (frame + 1), 0, 0])
        run.advance_frame()


def test_a_steered_run_is_recorded_as_a_scene_that_replays_it_bit_for_bit(fresh_dir):
    steered, replay = fresh_dir / "steered", fresh_dir / "replay"
    with lamina.Run(NOTCHES, steered, threads=1) as run:
        steer_every_frame(run, 0, -0.002, 6)
    stats = untimed_stats(steered)
    assert sum(line["new_cuts"] for line in stats) > 0
    resolved = json.loads((steered / "scene.resolved.json").read_text())
    assert len(resolved["handles"][0]["keyframes"]) == 7
    lamina_cli("run", steered / "scene.resolved.json", "-o", replay, "--threads", "1",
               "--progress", "none")
    # The checkpoints before the last steer name the scene as it stood then.
    assert_same_run(steered, replay, scene_hashes=False)
    last = "checkpoints/00006.ckpt"
    assert (steered / last).read_bytes() == (replay / last).read_bytes()
    # The manifest names the steered scene, not the one the run started from.
    unsteered = fresh_dir / "unsteered"
    lamina_cli("run", NOTCHES, "-o", unsteered, "--frames", "1", "--progress", "none")
    hashes = [json.loads((f / "manifest.json").read_text())["scene_hash"]
              for f in (steered, replay, unsteered)]
    assert hashes[0] == hashes[1] != hashes[2]


def test_a_closed_run_resumes_from_python_or_the_command_line_to_the_same_bytes(fresh_dir):
    whole, by_python, by_cli = (fresh_dir / n for n in ("whole", "python", "cli"))
    with lamina.Run(NOTCHES, whole, threads=1) as run:
        steer_every_frame(run, 2, 0.002, 6)
    for out in (by_python, by_cli):
        run = lamina.Run(NOTCHES, out, threads=1)
        steer_every_frame(run, 2, 0.002, 3)
        outcome = run.close()
        assert outcome["exit_code"] == 130 and outcome["frames_done"] == 3
        summary = json.loads((out / "summary.json").read_text())
        assert summary["status"] == "interrupted" and (out / "checkpoints" / "00003.ckpt").exists()
    resumed = lamina.resume(by_python, threads=1)
    assert resumed.simulation.frame == 3
    for frame in range(3, 6):
        resumed.simulation.steer_handle(2, translate=[0.002 * (frame + 1), 0, 0])
        resumed.advance_frame()
    assert resumed.closed and resumed.outcome["exit_code"] == 0
    # The command line resumes the first three frames' keyframes only: the grip holds after.
    lamina_cli("resume", by_cli, "--threads", "1", "--progress", "none")
    assert_same_run(whole, by_python, scene_hashes=False, same_checkpoints=False)
    assert untimed_stats(by_cli)[:3] == untimed_stats(whole)[:3]
    held = json.loads((by_cli / "scene.resolved.json").read_text())["handles"][2]["keyframes"]
    assert held[-1]["t"] == pytest.approx(3 / 30) and held[-1]["translate"] == [0.006, 0, 0]


def test_a_run_refuses_what_lamina_run_refuses(fresh_dir):
    out = fresh_dir / "out"
    lamina.run(SMALL, out, threads=1, frames=1)
    with pytest.raises(lamina.UsageError, match="--force"):
        lamina.Run(SMALL, out)
    run = lamina.Run(SMALL, out, force=True, frames=2, threads=1)
    run.simulation.advance_substep()
    run.advance_frame()
    run.simulation.advance_frame()
    with pytest.raises(lamina.UsageError, match="through the run"):
        run.advance_frame()
    run.close()
    with pytest.raises(lamina.UsageError, match="closed"):
        run.advance_frame()
    with pytest.raises(lamina.SceneError) as caught:
        lamina.Run({"version": 1}, fresh_dir / "never")
    assert caught.value.pointer is None and not (fresh_dir / "never").exists()
    with pytest.raises(lamina.MissingInputError):
        lamina.resume(fresh_dir / "no_run")


def test_run_continue_skips_a_finished_run_and_resumes_a_killed_one(fresh_dir):
    out, whole = fresh_dir / "out", fresh_dir / "whole"
    lamina.run(SMALL, whole, threads=1)
    lamina.run(SMALL, out, threads=1)
    done = lamina_cli("run", SMALL, "-o", out, "--continue", "--progress", "none")
    assert "already done" in done.stderr
    # Killed after frame 2's checkpoint: no summary, no later checkpoint.
    (out / "summary.json").unlink()
    (out / "checkpoints" / "00004.ckpt").unlink()
    lamina_cli("run", SMALL, "-o", out, "--continue", "--threads", "1", "--progress", "none")
    assert "resuming at frame 2" in (out / "log.txt").read_text()
    assert_same_run(whole, out)
    other = lamina_cli("run", SMALL, "-o", out, "--continue", "--set", "seed=3", check=False)
    assert other.returncode == 2 and "another scene" in other.stderr
