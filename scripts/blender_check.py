"""A second opinion on hula-cad's .glb: imports it into Blender (background mode) and prints
what Blender sees: the animation's frame range, the meshes (vertices, shape keys, armature) and
the world position of one vertex of each mesh at one frame, with the modifiers (skinning) and
shape keys applied.

Run through scripts/blender-check.sh, or directly:
    blender --background --factory-startup --python scripts/blender_check.py -- FILE.glb [FRAME] [FPS]

The scene's frame rate is set to FPS (default 30, hula-cad's export rate) before the import, so
Blender's frame k is the file's k-th sample.
"""
import json
import sys

import bpy

try:
    import numpy
    # Debian 12's Blender 3.4 glTF importer still uses numpy.bool, which numpy 1.24 removed
    if "bool" not in numpy.__dict__:
        numpy.bool = numpy.bool_
except ImportError:
    pass  # Blender's importer then names what is missing

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if not args:
    print("usage: blender -b -P blender_check.py -- FILE.glb [FRAME]")
    sys.exit(2)
path = args[0]
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = int(args[2]) if len(args) > 2 else 30
scene.render.fps_base = 1.0
bpy.ops.import_scene.gltf(filepath=path)
actions = [a.name for a in bpy.data.actions]
ranges = [a.frame_range for a in bpy.data.actions]
start = int(round(min(r[0] for r in ranges))) if ranges else scene.frame_start
end = int(round(max(r[1] for r in ranges))) if ranges else scene.frame_end
frame = int(args[1]) if len(args) > 1 else (start + end) // 2
scene.frame_set(frame)
depsgraph = bpy.context.evaluated_depsgraph_get()
meshes = []
for obj in scene.objects:
    if obj.type != "MESH":
        continue
    keys = obj.data.shape_keys.key_blocks if obj.data.shape_keys else []
    armature = next((m.object.name for m in obj.modifiers if m.type == "ARMATURE" and m.object), None)
    evaluated = obj.evaluated_get(depsgraph).to_mesh()
    v = obj.matrix_world @ evaluated.vertices[0].co
    # Blender is Z-up: glTF (x, y, z) is Blender (x, -z, y)
    meshes.append({
        "name": obj.name,
        "vertices": len(obj.data.vertices),
        "shape_keys": max(len(keys) - 1, 0),
        "armature": armature,
        "vertex_0_at_frame_gltf_m": [round(v.x, 5), round(v.z, 5), round(-v.y, 5)],
    })
    obj.evaluated_get(depsgraph).to_mesh_clear()
print("BLENDER_CHECK " + json.dumps({
    "file": path,
    "blender": bpy.app.version_string,
    "fps": scene.render.fps,
    "frame_start": start,
    "frame_end": end,
    "frames": end - start + 1,
    "duration_s": (end - start) / scene.render.fps,
    "actions": actions,
    "frame": frame,
    "images": [i.name for i in bpy.data.images],
    "meshes": meshes,
}, indent=1))
