# Renders the reference head's preview (assets/head/reference.png) with Blender's Cycles:
#
#     blender -b -P assets/head/render-preview.py -- assets/head/reference.glb assets/head/reference.png
#
# A three-quarter view of the whole head, a key, a fill and a rim light, vertex colours as the base
# colour, 64 samples with a fixed seed (the same pixels on one machine; not bit-exact across CPUs).
# Debian's Blender 3.4 glTF importer needs `numpy.bool`, which recent numpy removed: set it first.
import math
import sys

import numpy

numpy.bool = bool

import bpy  # noqa: E402
from mathutils import Vector  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
src, out = args[0], args[1]

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=src)
scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.samples = 64
scene.cycles.seed = 1
scene.cycles.use_denoising = False
scene.render.resolution_x = 360
scene.render.resolution_y = 400
scene.view_settings.view_transform = "Standard"

world = bpy.data.worlds.new("backdrop")
scene.world = world
world.use_nodes = True
background = world.node_tree.nodes["Background"]
background.inputs[0].default_value = (0.35, 0.37, 0.40, 1.0)
background.inputs[1].default_value = 0.35

for mat in bpy.data.materials:
    bsdf = next((n for n in mat.node_tree.nodes if n.type == "BSDF_PRINCIPLED"), None)
    if bsdf is not None:
        bsdf.inputs["Roughness"].default_value = 0.55

# glTF's +Y up, +Z forward is Blender's +Z up, -Y forward: the face looks toward -Y.
target = Vector((0.0, 0.03, 0.03))


def aim(obj, at):
    obj.rotation_euler = (at - obj.location).to_track_quat("-Z", "Y").to_euler()


for name, loc, energy, size in [
    ("key", (0.35, -0.55, 0.45), 14.0, 0.4),
    ("fill", (-0.5, -0.4, 0.05), 5.0, 0.6),
    ("rim", (0.0, 0.5, 0.4), 6.0, 0.4),
]:
    light = bpy.data.lights.new(name, "AREA")
    light.energy = energy
    light.size = size
    obj = bpy.data.objects.new(name, light)
    scene.collection.objects.link(obj)
    obj.location = loc
    aim(obj, Vector((0.0, 0.03, 0.0)))

camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
scene.collection.objects.link(camera)
scene.camera = camera
camera.data.lens = 70
yaw, elevation, distance = math.radians(35.0), math.radians(4.0), 0.6
camera.location = target + distance * Vector(
    (math.sin(yaw) * math.cos(elevation), -math.cos(yaw) * math.cos(elevation), math.sin(elevation))
)
aim(camera, target)

scene.render.filepath = out
bpy.ops.render.render(write_still=True)
