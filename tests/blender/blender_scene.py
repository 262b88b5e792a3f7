"""blender_scene.py — run inside Blender (blender -b --factory-startup
--python blender_scene.py -- ARGS): install the add-on from its zip into a
fresh scene, rebuild a `pseq render` scene file's camera and diffuse
spheres and rectangles (spec/scene.md §3, §5; y-up converted by the
add-on's axes module), light it through one of the add-on's importers, and
render frames with Cycles to OUT.NNNN.exr (linear radiance, alpha = coverage).

  --addon ZIP --scene SCENE.json --out PREFIX --samples N
  --probe-per-frame LIGHTS.json PATTERN OBJECT [--mapping-deg D]
  --lights LIGHTS.json
  --volume VDB                the lighting volume, on a black world
  --absorb                    with --volume: its material made absorbing only (no
                              emission or scattering) against a white world, the
                              film opaque, so each pixel is the transmittance
  --bake PSEQ                 after --lights: the far field baked into every
                              object's vertices (the add-on's far-field bake; its
                              emission seen by the camera only: direct light)
  --subdivide N               rectangles as N×N-cell grids (vertices for --bake),
                              their normals towards the camera
  --point-pixels              sample pixel centres only (no box filter)
  --frames A B                render only these frames
"""
import argparse
import json
import math
import os
import sys
import time

import bpy
import mathutils

args = argparse.ArgumentParser()
args.add_argument("--addon", required=True)
args.add_argument("--scene", required=True)
args.add_argument("--out", required=True)
args.add_argument("--samples", type=int, default=16)
args.add_argument("--probe-per-frame", nargs=3, metavar=("LIGHTS", "PATTERN", "OBJECT"))
args.add_argument("--mapping-deg", type=float)
args.add_argument("--lights")
args.add_argument("--volume")
args.add_argument("--bake")
args.add_argument("--absorb", action="store_true")
args.add_argument("--subdivide", type=int, default=1)
args.add_argument("--point-pixels", action="store_true", help="sample pixel centres only")
args.add_argument("--frames", nargs=2, type=int, help="render only these (default: the scene's)")
a = args.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])

# the add-on as a user installs it, into the test's own user folder
bpy.ops.preferences.addon_install(filepath=os.path.abspath(a.addon), overwrite=True)
bpy.ops.preferences.addon_enable(module="probeseq_blender")
import probeseq_blender.axes as axes  # noqa: E402  (installed just above)

scene_file = json.load(open(a.scene))
scene = bpy.context.scene
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)
render = scene.render
render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = a.samples
scene.cycles.use_denoising = False
scene.cycles.max_bounces = 0  # direct light only, as max_depth 1
scene.cycles.seed = 1
render.film_transparent = True
scene.cycles.pixel_filter_type = "BOX"  # a box pixel, as pseq render's (spec/scene.md §5)
scene.cycles.filter_width = 0.01 if a.point_pixels else 1.0
cam_def = scene_file["camera"]
render.resolution_x, render.resolution_y = cam_def["width"], cam_def["height"]
render.resolution_percentage = 100
render.image_settings.file_format = "OPEN_EXR"
render.image_settings.color_depth = "32"
render.use_file_extension = True
frames = scene_file.get("render", {}).get("frames", [0, 0])
scene.world = bpy.data.worlds.new("black")  # the importers replace it; the factory one is grey
scene.world.color = (0, 0, 0)
scene.frame_start, scene.frame_end = frames


def vec(p):
    return mathutils.Vector(axes.to_blender(p))


def diffuse(name, color):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nodes = m.node_tree.nodes
    nodes.clear()
    d = nodes.new("ShaderNodeBsdfDiffuse")
    d.inputs["Color"].default_value = (*color, 1.0)
    d.inputs["Roughness"].default_value = 0.0  # Lambert
    out = nodes.new("ShaderNodeOutputMaterial")
    m.node_tree.links.new(d.outputs["BSDF"], out.inputs["Surface"])
    return m


materials = {k: diffuse(k, v.get("color", [0.8] * 3)) for k, v in scene_file["materials"].items()}
for i, o in enumerate(scene_file.get("objects", [])):
    name = o.get("name", f"object{i}")
    if o["type"] == "sphere":
        bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=o["radius"],
                                             location=vec(o.get("center", [0, 0, 0])))
        bpy.ops.object.shade_smooth()
    elif o["type"] == "rectangle":
        c, u, v = (vec(o[k]) for k in ("center", "u", "v"))
        if u.cross(v).dot(vec(scene_file["camera"]["position"]) - c) < 0:
            u, v = v, u  # the side the camera sees is the front (the bake's hemisphere)
        n = a.subdivide
        mesh = bpy.data.meshes.new(name)
        grid = [c + u * (2 * i / n - 1) + v * (2 * j / n - 1) for j in range(n + 1) for i in range(n + 1)]
        cells = [(j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i)
                 for j in range(n) for i in range(n)]
        mesh.from_pydata(grid, [], cells)
        bpy.context.collection.objects.link(bpy.data.objects.new(name, mesh))
        bpy.context.view_layer.objects.active = bpy.data.objects[name]
    else:
        raise SystemExit(f"blender_scene.py: object type {o['type']} is not rebuilt here")
    obj = bpy.context.view_layer.objects.active
    obj.name = name
    obj.data.materials.append(materials[o["material"]])
    base = obj.location.copy()
    for seg in o.get("motion", []):  # translate segments only (spec/scene.md §3.7)
        for f, t in zip(seg["frames"], seg["translate"]):
            obj.location = base + vec(t)
            obj.keyframe_insert("location", frame=f)
    if obj.animation_data:
        for curve in obj.animation_data.action.fcurves:
            for point in curve.keyframe_points:
                point.interpolation = "LINEAR"

cam = bpy.data.cameras.new("camera")
if cam_def.get("type", "perspective") == "orthographic":
    cam.type = "ORTHO"
    cam.ortho_scale = cam_def["height_m"] * max(1.0, cam_def["width"] / cam_def["height"])
else:
    cam.sensor_fit = "VERTICAL"
    cam.angle_y = math.radians(cam_def.get("fov", 40))
cam_obj = bpy.data.objects.new("camera", cam)
scene.collection.objects.link(cam_obj)
scene.camera = cam_obj
position, target = vec(cam_def["position"]), vec(cam_def["look_at"])
forward = (target - position).normalized()
right = forward.cross(vec(cam_def.get("up", [0, 1, 0]))).normalized()
up = right.cross(forward)
cam_obj.matrix_world = mathutils.Matrix((
    (right.x, up.x, -forward.x, position.x),
    (right.y, up.y, -forward.y, position.y),
    (right.z, up.z, -forward.z, position.z),
    (0, 0, 0, 1)))

if a.probe_per_frame:
    lights_path, pattern, target_name = a.probe_per_frame
    rel = os.path.relpath(os.path.abspath(pattern), os.path.dirname(os.path.abspath(lights_path)))
    bpy.context.view_layer.objects.active = bpy.data.objects[target_name]
    r = bpy.ops.import_scene.probeseq_probe_per_frame(filepath=lights_path, pattern=rel, target=target_name)
    assert r == {"FINISHED"}, r
    if a.mapping_deg is not None:  # the deliberately wrong turn the test must tell apart
        for n in scene.world.node_tree.nodes:
            if n.type == "MAPPING":
                n.inputs["Rotation"].default_value = (0, 0, math.radians(a.mapping_deg))
if a.lights:
    r = bpy.ops.import_scene.probeseq_lights(filepath=a.lights)
    assert r == {"FINISHED"}, r
if a.bake:
    for o in bpy.data.objects:
        o.select_set(o.type == "MESH")
    t0 = time.time()
    r = bpy.ops.import_scene.probeseq_far_field_bake(filepath=os.path.abspath(a.bake),
                                                     lights=os.path.abspath(a.lights) if a.lights else "",
                                                     lights_others=False)  # direct light only
    assert r == {"FINISHED"}, r
    print(f"blender_scene.py: bake {time.time() - t0:.1f} s")
if a.volume:
    r = bpy.ops.import_scene.probeseq_lighting_volume(filepath=a.volume)
    assert r == {"FINISHED"}, r
    scene.cycles.volume_step_rate = 0.25  # several steps per voxel
    if a.absorb:
        for n in bpy.data.materials["probeseq irradiance"].node_tree.nodes:
            if n.type == "PRINCIPLED_VOLUME":
                n.inputs["Emission Strength"].default_value = 0.0
                n.inputs["Color"].default_value = (0, 0, 0, 1)  # scattering albedo 0
                n.inputs["Absorption Color"].default_value = (0, 0, 0, 1)
        render.film_transparent = False
        scene.world.color = (1, 1, 1)

first, last = a.frames or (scene.frame_start, scene.frame_end)
for f in range(first, last + 1):
    scene.frame_set(f)
    render.filepath = f"{a.out}.{f:04d}.exr"
    bpy.ops.render.render(write_still=True)
    print(f"blender_scene.py: wrote {render.filepath}")
