"""ProcSpace's adaptor for Blender Geometry Nodes groups (docs/FORMATS.md, "Blender Geometry Nodes").

describe: turns a group's numeric inputs (their min, max and default) into a model file, and the objects of
the .blend whose Geometry Nodes modifier uses the group into its presets:
  blender -b --factory-startup -noaudio --python geonodes.py -- describe FILE.blend GROUP OUT.procspace.json
      [--name NAME] [--hold INPUT,...] [--processes N]
serve: the generator of that model file (procspace-generator-1): each request's params set the group's
inputs on an empty mesh, and the evaluated mesh is written as one glTF binary (+Y up, metres):
  blender -b --factory-startup -noaudio --python geonodes.py -- serve FILE.blend GROUP MODEL.procspace.json
"""
import argparse
import json
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from procspace_generator import PROTOCOL, reply_channel, serve  # noqa: E402

import bpy  # noqa: E402

PARTS = {"body", "panel", "rod", "base", "handle", "bark", "leaf"}  # procspace/models/mesh.hpp, Part
FALLBACK_PART = "body"  # for faces whose material is not named after a part
UNBOUNDED = 1e9  # an input whose |min| or |max| reaches this has no range to explore
SCRIPT = os.path.abspath(__file__)


def fail(message):
    sys.exit(f"geonodes: {message}")


def param_name(socket_name):
    """A parameter name from an input's name: 'Shade Top Radius' -> 'shade_top_radius'."""
    return re.sub(r"[^a-z0-9]+", "_", socket_name.lower()).strip("_")


def numeric_inputs(group, hold=()):
    """(parameter name, socket, component or None) for every numeric input of the group, in order: floats
    and ints as they are, booleans as 0/1, vectors as three parameters NAME_x, NAME_y, NAME_z."""
    out = []
    for socket in group.inputs:
        if socket.name in hold:
            continue
        if socket.type in {"VALUE", "INT", "BOOLEAN"}:
            out.append((param_name(socket.name), socket, None))
        elif socket.type == "VECTOR":
            out.extend((f"{param_name(socket.name)}_{axis}", socket, k) for k, axis in enumerate("xyz"))
    names = [name for name, _, _ in out]
    twice = sorted({n for n in names if names.count(n) > 1 or not n})
    if twice:
        fail(f"group '{group.name}': inputs give the same parameter name {twice}: rename them or --hold them")
    return out


def socket_range(socket):
    if socket.type == "BOOLEAN":
        return 0.0, 1.0
    return value_of(socket.min_value, None), value_of(socket.max_value, None)


def value_of(value, component):
    """A socket's (float32) value as the shortest decimal that reads back the same: 0.05, not 0.0500000007."""
    value = value[component] if component is not None else value
    return float(np.format_float_positional(np.float32(value)))


def describe_param(name, socket, component):
    lo, hi = socket_range(socket)
    if not (abs(lo) < UNBOUNDED and abs(hi) < UNBOUNDED and lo < hi):
        fail(f"input '{socket.name}' has no finite range (min {lo:g}, max {hi:g}): set its Min and Max in the "
             f"group's interface, or --hold it at its default")
    default = value_of(socket.default_value, component)
    if not lo <= default <= hi:
        fail(f"input '{socket.name}': default {default:g} is outside [{lo:g}, {hi:g}]")
    prior = {"kind": "uniform"} if socket.type in {"VALUE", "VECTOR"} else {"kind": "count", "snap": 1.0}
    description = socket.description or f"Geometry Nodes input '{socket.name}'"
    if component is not None:
        description += f" ({'xyz'[component]})"
    return {"name": name, "min": lo, "max": hi, "default": default, "description": description, "prior": prior}


def find_group(name):
    group = bpy.data.node_groups.get(name)
    if group is None or group.bl_idname != "GeometryNodeTree":
        known = sorted(g.name for g in bpy.data.node_groups if g.bl_idname == "GeometryNodeTree")
        fail(f"{bpy.data.filepath}: no Geometry Nodes group '{name}' (it has: {known})")
    return group


def presets_of(group, params):
    """The objects whose Geometry Nodes modifier uses the group: their input values (defaults where unset)."""
    presets = []
    for obj in sorted(bpy.data.objects, key=lambda o: o.name):
        for modifier in obj.modifiers:
            if modifier.type != "NODES" or modifier.node_group != group:
                continue
            values = {}
            for name, socket, component in params:
                value = value_of(modifier.get(socket.identifier, socket.default_value), component)
                lo, hi = socket_range(socket)
                if not lo <= value <= hi:
                    fail(f"object '{obj.name}': input '{socket.name}' = {value:g} is outside [{lo:g}, {hi:g}]")
                values[name] = value
            presets.append({"name": obj.name, "description": f"object '{obj.name}' in the .blend",
                            "values": values})
            break
    return presets


def in_dir(path, folder):
    """The path as the model file gives it: under the model file's folder as {dir}/..., else absolute."""
    path = os.path.abspath(path)
    rel = os.path.relpath(path, folder)
    return path if rel.startswith("..") else "{dir}/" + rel


def describe(args):
    group = find_group(args.group)
    hold = {h for h in args.hold.split(",") if h}
    missing = sorted(hold - {s.name for s in group.inputs})
    if missing:
        fail(f"--hold names inputs the group '{group.name}' does not have: {missing}")
    params = numeric_inputs(group, hold)
    if not params:
        fail(f"group '{group.name}' has no numeric inputs")
    out = os.path.abspath(args.out)
    folder = os.path.dirname(out)
    model = {
        "format": "procspace-model",
        "version": 1,
        "name": args.name or param_name(group.name).replace("_", "-"),
        "description": f"Blender Geometry Nodes group '{group.name}' of {os.path.basename(args.blend)}",
        "parameters": [describe_param(*p) for p in params],
        "presets": presets_of(group, params),
        "generator": {
            "command": ["blender", "-b", "--factory-startup", "-noaudio", "--python-exit-code", "1",
                        "--python", in_dir(SCRIPT, folder), "--", "serve", in_dir(args.blend, folder),
                        group.name, in_dir(out, folder)],
            "protocol": PROTOCOL,
            "processes": args.processes,
            "timeout_s": 60,
            "startup_timeout_s": 120,
        },
    }
    with open(out + ".tmp", "w") as f:
        json.dump(model, f, indent=2)
        f.write("\n")
    os.replace(out + ".tmp", out)
    print(f"wrote {out}: {len(params)} parameters, {len(model['presets'])} presets", file=sys.stderr)


def export_mesh(obj, out):
    """Writes the evaluated mesh of obj as a .glb whose materials are ProcSpace parts."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    mesh = bpy.data.meshes.new_from_object(obj.evaluated_get(depsgraph))
    if not mesh.materials:
        mesh.materials.append(None)
    for k, m in enumerate(mesh.materials):  # in place: clearing the slots would reset every face's index
        part = m.name if m and m.name in PARTS else FALLBACK_PART
        mesh.materials[k] = bpy.data.materials.get(part) or bpy.data.materials.new(part)
    baked = bpy.data.objects.new("procspace-mesh", mesh)
    bpy.context.scene.collection.objects.link(baked)
    for o in bpy.context.scene.objects:
        o.select_set(o == baked)
    try:
        bpy.ops.export_scene.gltf(filepath=out, export_format="GLB", use_selection=True, export_yup=True,
                                  export_apply=True, export_normals=True, export_texcoords=False,
                                  export_materials="EXPORT", export_colors=False, export_animations=False,
                                  export_skins=False, export_morph=False, export_cameras=False,
                                  export_lights=False)
    finally:
        bpy.data.objects.remove(baked, do_unlink=True)
        bpy.data.meshes.remove(mesh)


def serve_group(args):
    with open(args.model_file) as f:
        names = [p["name"] for p in json.load(f)["parameters"]]
    reply = reply_channel()
    bpy.ops.wm.open_mainfile(filepath=args.blend)
    group = find_group(args.group)
    by_name = {name: (socket, component) for name, socket, component in numeric_inputs(group)}
    unknown = [n for n in names if n not in by_name]
    if unknown:
        fail(f"{args.model_file} names parameters the group '{group.name}' does not have: {unknown} "
             f"(describe it again)")
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    obj = bpy.data.objects.new("procspace-model", bpy.data.meshes.new("procspace-model"))
    bpy.context.scene.collection.objects.link(obj)
    modifier = obj.modifiers.new(group.name, "NODES")
    modifier.node_group = group

    def make(params, out):
        for name, value in zip(names, params):
            socket, component = by_name[name]
            if socket.type == "INT":
                value = int(round(value))
            elif socket.type == "BOOLEAN":
                value = bool(round(value))
            if component is None:
                modifier[socket.identifier] = value
            else:  # in place: a new list (of doubles) would be reset to the default by the modifier
                modifier[socket.identifier][component] = value
        obj.update_tag()
        export_mesh(obj, out)

    serve(reply, make)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="geonodes.py", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    d = commands.add_parser("describe", help="write the model file of a group")
    d.add_argument("blend")
    d.add_argument("group")
    d.add_argument("out")
    d.add_argument("--name", default="", help="the model's name (default: the group's, lower-case)")
    d.add_argument("--hold", default="", help="inputs held at their defaults, comma-separated")
    d.add_argument("--processes", type=int, default=2, help="generator processes side by side")
    s = commands.add_parser("serve", help="be the generator of a model file")
    s.add_argument("blend")
    s.add_argument("group")
    s.add_argument("model_file")
    args = parser.parse_args(argv)
    if not os.path.isfile(args.blend):
        fail(f"{args.blend}: no such file")
    if args.command == "describe":
        bpy.ops.wm.open_mainfile(filepath=args.blend)
        describe(args)
    else:
        serve_group(args)


main()
