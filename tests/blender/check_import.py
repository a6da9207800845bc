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
# A textured layer shows its image: an image node reading the run's copy feeds the base colour.
textured = 0
for obj in objects:
    layer = obj["lamina_layer"]
    path = os.path.join(run_dir, "textures", "layer%d.png" % layer)
    if not os.path.exists(path):
        continue
    mat = obj.data.materials[0]
    images = [n for n in mat.node_tree.nodes if n.type == "TEX_IMAGE"]
    assert len(images) == 1, (layer, [n.type for n in mat.node_tree.nodes])
    image = images[0].image
    assert os.path.samefile(bpy.path.abspath(image.filepath), path), image.filepath
    assert image.size[0] > 0 and image.size[1] > 0, (layer, tuple(image.size))
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    assert bsdf.inputs["Base Color"].is_linked, layer
    textured += 1
want = sum(1 for l in range(layers) if os.path.exists(os.path.join(run_dir, "textures",
                                                                    "layer%d.png" % l)))
assert want > 0, "the test run has no textured layer"
assert textured == want, (textured, want)
print(f"lamina import checked: {len(objects)} layer objects, {checked} frame meshes, {textured} textured")
