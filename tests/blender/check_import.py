"""Runs inside Blender (background): imports a lamina run folder with
share/blender/import_lamina.py and checks what Blender ends up showing against the run's
PLY frames. Exits non-zero on the first mismatch.
    blender -b --factory-startup --python-exit-code 1 --python tests/blender/check_import.py -- RUN_DIR
"""

import json
import os
import sys

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "share", "blender"))
import import_lamina  # noqa: E402

run_dir = sys.argv[sys.argv.index("--") + 1]
import_lamina.import_run(run_dir)
scene = bpy.context.scene
frames = import_lamina.list_frames(run_dir)
objects = [o for o in scene.objects if "lamina_layer" in o]
with open(os.path.join(run_dir, "scene.resolved.json")) as f:
    layers = len(json.load(f)["sheet"]["layers"])
assert len(frames) == layers, f"frames of {len(frames)} layers for {layers}"
assert len(objects) == layers, f"{len(objects)} objects for {layers} layers"
assert scene.frame_end == max(max(v) for v in frames.values()), scene.frame_end

checked = 0
numbers = frames[min(frames)]
for frame in sorted({numbers[0], numbers[len(numbers) // 2], numbers[-1]}):
    scene.frame_set(frame)
    for obj in objects:
        layer = obj["lamina_layer"]
        ply = import_lamina.read_ply(os.path.join(run_dir, "frames",
                                                  "layer%d_%05d.ply" % (layer, frame)))
        v = ply["vertex"]["props"]
        mesh = obj.data
        assert len(mesh.vertices) == ply["vertex"]["count"], (frame, layer, len(mesh.vertices))
        assert len(mesh.polygons) == ply["face"]["count"], (frame, layer, len(mesh.polygons))
        # Blender stores float32 coordinates: compare to 1e-6 m.
        worst = max(abs(a - b) for mv, x, y, z in zip(mesh.vertices, v["x"], v["y"], v["z"])
                    for a, b in zip(mv.co, (x, y, z)))
        assert worst < 1e-6, (frame, layer, worst)
        uv = mesh.uv_layers["material"]
        loop = mesh.loops[0]
        got = uv.data[loop.index].uv
        want = (v["u"][loop.vertex_index], v["v"][loop.vertex_index])
        assert abs(got[0] - want[0]) < 1e-6 and abs(got[1] - want[1]) < 1e-6, (got, want)
        assert mesh.materials and mesh.materials[0].name.startswith("lamina_layer"), frame
        checked += 1
print(f"lamina import checked: {len(objects)} layer objects, {checked} frame meshes")
