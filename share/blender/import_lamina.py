"""Import a lamina run folder into Blender as animated meshes.

One object per layer. Every frame's PLY becomes its own mesh (the topology changes
whenever the sheet tears, so shape keys cannot hold it); a frame-change handler swaps
the object's mesh as the timeline moves. u, v become the UV map "material", the layer
colours from scene.resolved.json become the materials' base colours, and a layer with a
texture (textures/layer<L>.png in the run folder) gets it as an image node over that UV map,
scaled by the texture's size in metres and repeated.

Use from the command line:
    blender --python share/blender/import_lamina.py -- out/default
or paste into Blender's Text Editor, set RUN_DIR below and press Run Script.
The frame PLYs are read on demand and cached as meshes named lamina_L<layer>_<frame>.
"""

import json
import os
import re
import struct
import sys

try:
    import bpy
except ImportError:  # the PLY reader below also works outside Blender
    bpy = None

RUN_DIR = ""  # set this when running from the Text Editor

_TYPES = {
    "char": "b", "int8": "b", "uchar": "B", "uint8": "B",
    "short": "h", "int16": "h", "ushort": "H", "uint16": "H",
    "int": "i", "int32": "i", "uint": "I", "uint32": "I",
    "float": "f", "float32": "f", "double": "d", "float64": "d",
}


def read_ply(path):
    """Reads a binary little-endian PLY: {element: {"count": n, "props": {name: [values]}}}."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    elements = []
    for line in data[:end].decode("ascii").splitlines():
        words = line.split()
        if not words:
            continue
        if words[0] == "format" and words[1] != "binary_little_endian":
            raise ValueError(f"{path}: only binary_little_endian PLY is supported")
        if words[0] == "element":
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property":
            if words[1] == "list":
                elements[-1][2].append((words[4], words[2], words[3]))
            else:
                elements[-1][2].append((words[2], None, words[1]))
    out, pos = {}, end
    for name, count, props in elements:
        columns = {p[0]: [] for p in props}
        if all(p[1] is None for p in props):
            # Fixed-size rows: unpack the whole element at once.
            fmt = "<" + "".join(_TYPES[p[2]] for p in props)
            size = struct.calcsize(fmt)
            for row in struct.iter_unpack(fmt, data[pos:pos + size * count]):
                for p, v in zip(props, row):
                    columns[p[0]].append(v)
            pos += size * count
        else:
            for _ in range(count):
                for pname, count_type, item_type in props:
                    if count_type is None:
                        fmt = "<" + _TYPES[item_type]
                        columns[pname].append(struct.unpack_from(fmt, data, pos)[0])
                        pos += struct.calcsize(fmt)
                    else:
                        cfmt = "<" + _TYPES[count_type]
                        n = struct.unpack_from(cfmt, data, pos)[0]
                        pos += struct.calcsize(cfmt)
                        ifmt = "<%d%s" % (n, _TYPES[item_type])
                        columns[pname].append(list(struct.unpack_from(ifmt, data, pos)))
                        pos += struct.calcsize(ifmt)
        out[name] = {"count": count, "props": columns}
    return out


def list_frames(run_dir):
    """{layer: sorted frame numbers} from frames/layer<L>_<FFFFF>.ply."""
    layers = {}
    pattern = re.compile(r"layer(\d+)_(\d+)\.ply$")
    for name in os.listdir(os.path.join(run_dir, "frames")):
        m = pattern.match(name)
        if m:
            layers.setdefault(int(m.group(1)), []).append(int(m.group(2)))
    return {k: sorted(v) for k, v in layers.items()}


def layer_colors(run_dir):
    try:
        with open(os.path.join(run_dir, "scene.resolved.json")) as f:
            scene = json.load(f)
        colors = []
        for layer in scene.get("sheet", {}).get("layers", []):
            c = layer.get("color", [0.85, 0.85, 0.8])
            if isinstance(c, str):  # "#rrggbb", sRGB → linear
                c = [int(c[i:i + 2], 16) / 255.0 for i in (1, 3, 5)]
                c = [v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4 for v in c]
            colors.append(c)
        return colors
    except (OSError, ValueError):
        return []


def layer_textures(run_dir):
    """[(path, [w, h]) or None] per layer: the run's copy of each layer's texture."""
    try:
        with open(os.path.join(run_dir, "scene.resolved.json")) as f:
            scene = json.load(f)
    except (OSError, ValueError):
        return []
    out = []
    for i, layer in enumerate(scene.get("sheet", {}).get("layers", [])):
        tex = layer.get("texture")
        path = os.path.join(run_dir, "textures", "layer%d.png" % i)
        if isinstance(tex, dict) and os.path.exists(path):
            out.append((path, tex.get("size", [1.0, 1.0])))
        else:
            out.append(None)
    return out


def _add_texture(mat, path, size):
    """Base colour from the image at UV "material" / size (metres → image units), repeated."""
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    bsdf = nodes.get("Principled BSDF")
    coords = nodes.new("ShaderNodeUVMap")
    coords.uv_map = "material"
    mapping = nodes.new("ShaderNodeMapping")
    mapping.inputs["Scale"].default_value = (1.0 / size[0], 1.0 / size[1], 1.0)
    image = nodes.new("ShaderNodeTexImage")
    image.image = bpy.data.images.load(path, check_existing=True)
    image.extension = "REPEAT"
    links.new(coords.outputs["UV"], mapping.inputs["Vector"])
    links.new(mapping.outputs["Vector"], image.inputs["Vector"])
    if bsdf is not None:
        links.new(image.outputs["Color"], bsdf.inputs["Base Color"])


def _mesh_for(run_dir, layer, frame):
    name = "lamina_L%d_%05d" % (layer, frame)
    mesh = bpy.data.meshes.get(name)
    if mesh is not None:
        return mesh
    ply = read_ply(os.path.join(run_dir, "frames", "layer%d_%05d.ply" % (layer, frame)))
    v = ply["vertex"]["props"]
    verts = list(zip(v["x"], v["y"], v["z"]))
    faces = ply["face"]["props"]["vertex_indices"]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    uv = mesh.uv_layers.new(name="material")
    us, vs = v["u"], v["v"]
    for loop in mesh.loops:
        uv.data[loop.index].uv = (us[loop.vertex_index], vs[loop.vertex_index])
    mesh.use_fake_user = True  # keep cached meshes while no object uses them
    mesh.update()
    return mesh


def _show_frame(scene):
    run_dir = scene.get("lamina_run")
    if not run_dir:
        return
    for obj in scene.objects:
        if "lamina_layer" not in obj:
            continue
        frames = list(obj["lamina_frames"])
        target = scene.frame_current - scene.get("lamina_start", 0)
        # The newest frame at or before the current one (output.every may skip frames).
        shown = frames[0]
        for f in frames:
            if f <= target:
                shown = f
        mats = list(obj.data.materials)
        obj.data = _mesh_for(run_dir, obj["lamina_layer"], shown)
        if not obj.data.materials and mats:
            obj.data.materials.append(mats[0])


if bpy is not None:
    _show_frame = bpy.app.handlers.persistent(_show_frame)


def import_run(run_dir, start_frame=0):
    """Creates one object per layer, animated over the run's frames."""
    run_dir = os.path.abspath(run_dir)
    scene = bpy.context.scene
    scene["lamina_run"] = run_dir
    scene["lamina_start"] = start_frame
    frames = list_frames(run_dir)
    colors = layer_colors(run_dir)
    textures = layer_textures(run_dir)
    collection = bpy.data.collections.new(os.path.basename(run_dir.rstrip("/")))
    scene.collection.children.link(collection)
    last = 0
    for layer, numbers in sorted(frames.items()):
        mesh = _mesh_for(run_dir, layer, numbers[0])
        obj = bpy.data.objects.new("layer%d" % layer, mesh)
        obj["lamina_layer"] = layer
        obj["lamina_frames"] = numbers
        mat = bpy.data.materials.new("lamina_layer%d" % layer)
        c = colors[layer] if layer < len(colors) else [0.85, 0.85, 0.8]
        mat.diffuse_color = (c[0], c[1], c[2], 1.0)
        mat.use_nodes = True
        bsdf = mat.node_tree.nodes.get("Principled BSDF")
        if bsdf is not None:
            bsdf.inputs["Base Color"].default_value = (c[0], c[1], c[2], 1.0)
        if layer < len(textures) and textures[layer] is not None:
            _add_texture(mat, *textures[layer])
        mesh.materials.append(mat)
        collection.objects.link(obj)
        last = max(last, numbers[-1])
    scene.frame_start = start_frame
    scene.frame_end = start_frame + last
    if _show_frame not in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.append(_show_frame)
    _show_frame(scene)


if __name__ == "__main__" and bpy is not None:
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    path = args[0] if args else RUN_DIR
    if not path:
        raise SystemExit("usage: blender --python import_lamina.py -- RUN_FOLDER")
    import_run(path)
