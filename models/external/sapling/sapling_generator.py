"""ProcSpace generator for Blender's Sapling Tree Gen (docs/FORMATS.md, "Generator protocol").
Run by ProcSpace as: blender -b --factory-startup --python sapling_generator.py -- sapling.procspace.json
Each request's params (in the model file's order) set bpy.ops.curve.tree_add's options of the same name
("key" or "key.level"); everything else is held at FIXED below. The bark and the leaves become meshes named
after ProcSpace's parts ("bark", "leaf") and are written as one glTF binary (+Y up, metres)."""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from procspace_generator import reply_channel, serve  # noqa: E402

import bpy  # noqa: E402

# Held fixed (docs/MODELS.md, "External models"): the crown is always the custom envelope (shape 8) with
# continuous customShape values; the rest are Sapling's defaults or the settings all presets share.
FIXED = {
    "shape": "8", "shapeS": "4", "bevel": True, "bevelRes": 1, "resU": 2, "curveRes": (8, 5, 3, 1),
    "seed": 0, "scaleV": 0.0, "lengthV": (0, 0, 0, 0), "handleType": "0", "prune": False,
    "leafShape": "hex", "leafDist": "6", "rMode": "rotate", "splitByLen": True, "autoTaper": True,
    "useParentAngle": True, "useArm": False, "armAnim": False, "leafAnim": False, "makeMesh": False,
}
INTEGER = {"levels", "branches", "baseSplits", "leaves", "curveRes", "nrings", "resU", "bevelRes"}
LEAF_BUDGET = 20000


def tree_options(names, values):
    """tree_add's keyword arguments for one parameter vector."""
    options = dict(FIXED)
    props = bpy.ops.curve.tree_add.get_rna_type().properties
    for name, value in zip(names, values):
        key, _, level = name.partition(".")
        if key in INTEGER:
            value = int(round(value))
        if level:
            if key not in options:
                options[key] = list(props[key].default_array)
            options[key] = list(options[key])
            options[key][int(level)] = value
        else:
            options[key] = value
    # The leaves grow on the last level's branches: at most LEAF_BUDGET in all (nominal branch counts), so
    # that a dense free draw stays a tree of seconds, not minutes.
    last_level_branches = 1
    for level in range(1, options.get("levels", 3)):
        last_level_branches *= max(1, options["branches"][level])
    options["leaves"] = min(options.get("leaves", 0), LEAF_BUDGET // last_level_branches)
    options["showLeaves"] = options["leaves"] > 0
    return options


def clear_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for blocks in (bpy.data.meshes, bpy.data.curves, bpy.data.materials, bpy.data.armatures):
        for block in list(blocks):
            blocks.remove(block)


def part_object(source, part, depsgraph):
    """A mesh object with the evaluated geometry of source (curve or mesh), in world space, material part."""
    mesh = bpy.data.meshes.new_from_object(source.evaluated_get(depsgraph))
    mesh.transform(source.matrix_world)
    mesh.materials.clear()
    mesh.materials.append(bpy.data.materials.get(part) or bpy.data.materials.new(part))
    obj = bpy.data.objects.new(part, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def make_tree(options, out):
    clear_scene()
    bpy.ops.curve.tree_add(**options)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    sources = [o for o in bpy.data.objects if o.type in {"CURVE", "MESH"}]
    parts = []
    for obj in sources:
        part = "leaf" if obj.type == "MESH" else "bark"
        parts.append(part_object(obj, part, depsgraph))
    for obj in sources:
        bpy.data.objects.remove(obj, do_unlink=True)
    bpy.ops.export_scene.gltf(filepath=out, export_format="GLB", export_yup=True, export_apply=True,
                              export_normals=True, export_texcoords=False, export_materials="EXPORT",
                              export_colors=False, export_animations=False, export_skins=False,
                              export_morph=False, export_cameras=False, export_lights=False)


def main():
    model_file = sys.argv[sys.argv.index("--") + 1]
    with open(model_file) as f:
        names = [p["name"] for p in json.load(f)["parameters"]]
    reply = reply_channel()
    bpy.ops.preferences.addon_enable(module="add_curve_sapling")
    props = bpy.ops.curve.tree_add.get_rna_type().properties
    unknown = [n for n in names if n.partition(".")[0] not in props]
    if unknown:
        sys.exit(f"sapling_generator: {model_file} names options tree_add does not have: {unknown}")

    serve(reply, lambda params, out: make_tree(tree_options(names, params), out))


main()
