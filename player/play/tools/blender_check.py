# Imports a .glb into an empty Blender scene and prints one line of JSON about what arrived:
#   blender -b --factory-startup --python blender_check.py -- FILE.glb
# Used by the export test (tests/external.rs) to check that the animation imports.
import json
import sys

import bpy

path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
report = {"meshes": 0, "armatures": 0, "bones": [], "shape_keys": [], "actions": [], "vertices": 0}
for ob in bpy.data.objects:
    if ob.type == "MESH":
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
report["fps"] = bpy.context.scene.render.fps
print("VISEMA_BLENDER_REPORT " + json.dumps(report, sort_keys=True))
