# Imports a .glb into an empty Blender scene and prints what arrived, as one line of JSON:
#   blender -b --factory-startup --python blender_check.py -- FILE.glb [TIME_S]
# With TIME_S, the line also holds the evaluated (skinned + shape-keyed) vertex positions at
# that time, converted back to glTF axes (+Y up), so a test can compare them with the player.
# Used by tests/external.rs.
import json
import sys

import bpy
import numpy

# Debian's Blender 3.4 glTF importer still uses `numpy.bool`, which numpy 1.24 removed (a
# packaging mismatch unrelated to the file being checked); restore the alias it expects.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

args = sys.argv[sys.argv.index("--") + 1:]
path = args[0]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
scene = bpy.context.scene
report = {"meshes": 0, "armatures": 0, "bones": [], "shape_keys": [], "actions": [], "vertices": 0}
mesh_ob = None
for ob in bpy.data.objects:
    if ob.type == "MESH":
        mesh_ob = ob
        report["meshes"] += 1
        report["vertices"] += len(ob.data.vertices)
        keys = ob.data.shape_keys
        if keys is not None:
            report["shape_keys"] = [
                {"name": k.name, "min": k.slider_min, "max": k.slider_max} for k in keys.key_blocks
            ]
    elif ob.type == "ARMATURE":
        report["armatures"] += 1
        report["bones"] = [b.name for b in ob.data.bones]
for a in bpy.data.actions:
    report["actions"].append({"name": a.name, "frame_range": list(a.frame_range)})
report["fps"] = scene.render.fps / scene.render.fps_base
if len(args) > 1 and mesh_ob is not None:
    frame = float(args[1]) * report["fps"]
    scene.frame_set(int(frame), subframe=frame - int(frame))
    dg = bpy.context.evaluated_depsgraph_get()
    ev = mesh_ob.evaluated_get(dg)
    m = ev.to_mesh()
    mw = ev.matrix_world
    # Blender is +Z up; the importer mapped glTF (x, y, z) to (x, -z, y).
    report["evaluated"] = [[w.x, w.z, -w.y] for w in (mw @ v.co for v in m.vertices)]
    ev.to_mesh_clear()
print("VISEMA_BLENDER_REPORT " + json.dumps(report, sort_keys=True))
