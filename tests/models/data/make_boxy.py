"""A Geometry Nodes group for the adaptor's tests (models/external/geonodes/geonodes.py): a cube moved by a
Vector input, made taller by a Boolean one, and an Int input with Blender's default unbounded range; one
object using it. Run: blender -b --factory-startup --python make_boxy.py -- OUT.blend"""
import sys

import bpy

for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj, do_unlink=True)
group = bpy.data.node_groups.new("Boxy", "GeometryNodeTree")
offset = group.inputs.new("NodeSocketVector", "Offset")
offset.min_value, offset.max_value, offset.default_value = -1.0, 1.0, (0.1, 0.2, 0.3)
tall = group.inputs.new("NodeSocketBool", "Tall")
group.inputs.new("NodeSocketInt", "Seed")
group.outputs.new("NodeSocketGeometry", "Geometry")
nodes, links = group.nodes, group.links
inputs, output = nodes.new("NodeGroupInput"), nodes.new("NodeGroupOutput")
size = nodes.new("GeometryNodeSwitch")
size.input_type = "VECTOR"
# The Switch node has a False/True pair per type (Blender 3.4): 8 and 9 are the vectors', output 3 theirs.
size.inputs[8].default_value = (1.0, 1.0, 1.0)
size.inputs[9].default_value = (1.0, 1.0, 3.0)
links.new(inputs.outputs["Tall"], size.inputs[0])
cube = nodes.new("GeometryNodeMeshCube")
links.new(size.outputs[3], cube.inputs["Size"])
move = nodes.new("GeometryNodeTransform")
links.new(cube.outputs["Mesh"], move.inputs["Geometry"])
links.new(inputs.outputs["Offset"], move.inputs["Translation"])
links.new(move.outputs["Geometry"], output.inputs[0])
obj = bpy.data.objects.new("tall_box", bpy.data.meshes.new("tall_box"))
bpy.context.scene.collection.objects.link(obj)
modifier = obj.modifiers.new("Boxy", "NODES")
modifier.node_group = group
modifier[tall.identifier] = True
modifier[offset.identifier][:] = (0.5, 0.0, -0.5)
bpy.ops.wm.save_as_mainfile(filepath=sys.argv[sys.argv.index("--") + 1])
