"""Builds the example Geometry Nodes group of docs/FORMATS.md ("Blender Geometry Nodes"): a table lamp
(base, stem and bulb, shade) with eleven numeric inputs, and six objects using it (the presets), saved as lamp.blend.
Run: blender -b --factory-startup -noaudio --python make_lamp.py -- OUT.blend"""
import os
import sys

import bpy

# name, socket type, min, max, default, description (metres; Blender's +Z up)
INPUTS = [
    ("Base Radius", "NodeSocketFloatDistance", 0.05, 0.25, 0.12, "radius of the base"),
    ("Base Height", "NodeSocketFloatDistance", 0.01, 0.08, 0.03, "height of the base"),
    ("Base Sides", "NodeSocketInt", 3, 48, 32, "sides of the base (4: a square base)"),
    ("Stem Height", "NodeSocketFloatDistance", 0.12, 1.4, 0.35, "height of the stem's top above the base"),
    ("Stem Radius", "NodeSocketFloatDistance", 0.005, 0.03, 0.012, "radius of the stem"),
    ("Arm Reach", "NodeSocketFloatDistance", 0.0, 0.45, 0.0, "the stem bends over to the shade, this far out"),
    ("Shade Height", "NodeSocketFloatDistance", 0.06, 0.45, 0.22, "height of the shade"),
    ("Shade Top Radius", "NodeSocketFloatDistance", 0.02, 0.3, 0.09, "radius of the shade's top"),
    ("Shade Bottom Radius", "NodeSocketFloatDistance", 0.04, 0.4, 0.17, "radius of the shade's bottom"),
    ("Shade Sides", "NodeSocketInt", 3, 48, 32, "sides of the shade (4: a square shade)"),
    ("Shade Drop", "NodeSocketFloatFactor", 0.0, 1.0, 0.3, "how far the shade hangs below the stem's top"),
]

# object name: values differing from the defaults
PRESETS = {
    "table_lamp": {},
    "floor_lamp": {"Base Radius": 0.18, "Stem Height": 1.35, "Shade Height": 0.32, "Shade Top Radius": 0.16,
                   "Shade Bottom Radius": 0.21, "Shade Drop": 0.2},
    "desk_lamp": {"Base Radius": 0.08, "Stem Radius": 0.007, "Arm Reach": 0.3, "Shade Height": 0.13,
                  "Shade Top Radius": 0.025, "Shade Bottom Radius": 0.085, "Shade Sides": 24, "Shade Drop": 0.9},
    "square_lamp": {"Base Radius": 0.1, "Base Sides": 4, "Stem Height": 0.3, "Shade Sides": 4,
                    "Shade Top Radius": 0.11, "Shade Bottom Radius": 0.15, "Shade Height": 0.2},
    "arc_lamp": {"Base Radius": 0.2, "Base Height": 0.06, "Stem Height": 1.2, "Arm Reach": 0.42,
                 "Shade Height": 0.16, "Shade Top Radius": 0.05, "Shade Bottom Radius": 0.22, "Shade Drop": 0.8},
    "bedside_lamp": {"Base Radius": 0.07, "Base Height": 0.07, "Base Sides": 6, "Stem Height": 0.14,
                     "Stem Radius": 0.022, "Shade Height": 0.15, "Shade Top Radius": 0.1,
                     "Shade Bottom Radius": 0.1, "Shade Sides": 6, "Shade Drop": 0.15},
}


class Builder:
    """Adds nodes left to right and links them; `value` is a socket or a number."""

    def __init__(self, group):
        self.group, self.nodes, self.links = group, group.nodes, group.links
        self.column = 0

    def node(self, kind, inputs=(), **props):
        n = self.nodes.new(kind)
        for key, value in props.items():
            setattr(n, key, value)
        for index, value in inputs:
            self.connect(value, n.inputs[index])
        n.location = (200 * self.column, -150 * (len(self.nodes) % 6))
        self.column += 1
        return n

    def connect(self, value, socket):
        if isinstance(value, bpy.types.NodeSocket):
            self.links.new(value, socket)
        else:
            socket.default_value = value

    def math(self, operation, a, b):
        return self.node("ShaderNodeMath", [(0, a), (1, b)], operation=operation).outputs[0]

    def xyz(self, x, y, z):
        return self.node("ShaderNodeCombineXYZ", [(0, x), (1, y), (2, z)]).outputs[0]

    def part(self, geometry, name):
        material = bpy.data.materials.get(name) or bpy.data.materials.new(name)
        return self.node("GeometryNodeSetMaterial", [(0, geometry), (2, material)]).outputs[0]


def build_group():
    group = bpy.data.node_groups.new("Lamp", "GeometryNodeTree")
    group.inputs.new("NodeSocketGeometry", "Geometry")  # unused: the lamp is made from nothing
    for name, kind, lo, hi, default, description in INPUTS:
        socket = group.inputs.new(kind, name)
        socket.min_value, socket.max_value, socket.default_value = lo, hi, default
        socket.description = description
    group.outputs.new("NodeSocketGeometry", "Geometry")
    b = Builder(group)
    i = b.node("NodeGroupInput").outputs
    top = b.math("ADD", i["Base Height"], i["Stem Height"])
    base = b.node("GeometryNodeMeshCylinder", [("Vertices", i["Base Sides"]), ("Radius", i["Base Radius"]),
                                               ("Depth", i["Base Height"])]).outputs["Mesh"]
    base = b.node("GeometryNodeTransform", [(0, base), (1, b.xyz(0, 0, b.math("MULTIPLY", i["Base Height"], 0.5)))])
    stem_top = b.xyz(0, 0, top)
    curve = b.node("GeometryNodeCurvePrimitiveBezierSegment",
                   [("Resolution", 24), ("Start", b.xyz(0, 0, i["Base Height"])), ("Start Handle", stem_top),
                    ("End Handle", stem_top), ("End", b.xyz(i["Arm Reach"], 0, top))], mode="POSITION")
    profile = b.node("GeometryNodeCurvePrimitiveCircle", [("Resolution", 12), ("Radius", i["Stem Radius"])])
    stem = b.node("GeometryNodeCurveToMesh", [(0, curve.outputs[0]), (1, profile.outputs[0]), (2, True)])
    bulb = b.node("GeometryNodeMeshUVSphere", [("Segments", 16), ("Rings", 8), ("Radius", 0.03)])
    bulb = b.node("GeometryNodeTransform", [(0, bulb.outputs["Mesh"]), (1, b.xyz(i["Arm Reach"], 0, top))])
    shade = b.node("GeometryNodeMeshCone", [("Vertices", i["Shade Sides"]), ("Radius Top", i["Shade Top Radius"]),
                                            ("Radius Bottom", i["Shade Bottom Radius"]),
                                            ("Depth", i["Shade Height"])], fill_type="NONE").outputs["Mesh"]
    # The cone stands on z = 0: its bottom goes to the stem's end, lowered by drop x its height.
    bottom = b.math("SUBTRACT", top, b.math("MULTIPLY", i["Shade Height"], i["Shade Drop"]))
    shade = b.node("GeometryNodeTransform", [(0, shade), (1, b.xyz(i["Arm Reach"], 0, bottom))])
    join = b.node("GeometryNodeJoinGeometry")
    parts = ((base.outputs[0], "base"), (stem.outputs[0], "rod"), (bulb.outputs[0], "rod"), (shade.outputs[0], "body"))
    for geometry, part in parts:
        b.links.new(b.part(geometry, part), join.inputs[0])
    b.links.new(join.outputs[0], b.node("NodeGroupOutput").inputs[0])
    return group


def main():
    out = os.path.abspath(sys.argv[sys.argv.index("--") + 1])
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    group = build_group()
    identifiers = {s.name: s.identifier for s in group.inputs}
    for k, (name, values) in enumerate(PRESETS.items()):
        obj = bpy.data.objects.new(name, bpy.data.meshes.new(name))
        bpy.context.scene.collection.objects.link(obj)
        obj.location.x = 0.6 * k
        modifier = obj.modifiers.new("Lamp", "NODES")
        modifier.node_group = group
        for input_name, value in values.items():
            modifier[identifiers[input_name]] = value
    bpy.ops.wm.save_as_mainfile(filepath=out + ".tmp.blend", compress=True, copy=True)
    os.replace(out + ".tmp.blend", out)
    print(f"wrote {out}: node group '{group.name}' ({len(INPUTS)} inputs), {len(PRESETS)} lamps")


main()
