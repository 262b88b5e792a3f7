"""noise_sphere.py — run inside Blender (blender -b --factory-startup --python
noise_sphere.py -- ARGS): bench-noise's sphere scene (tests/bench/bench-noise.c)
rendered by Cycles under one exported latlong, for the noise comparison of
issue 14 (tests/bench/bench-noise-cycles.sh).

  --tools DIR     tools/blender of the tree (the add-on's world shader, axes)
  --world EXR     the latlong (`pseq export exr --volume --float`)
  --out PREFIX    writes PREFIX.S.exr for each seed S (linear radiance, alpha = coverage)
  --samples N     Cycles samples per pixel (adaptive sampling off: exactly N)
  --px N --view M --radius R   image side, orthographic view height and sphere
                  radius in metres (bench-noise's SPHERE_PX, SPHERE_VIEW, SPHERE_R)
  --seeds N       renders with seeds 1..N (one start-up for all)

The scene is bench-noise's: a Lambertian sphere (albedo 0.75) at the origin,
an orthographic camera 1 m along probeseq's +z looking down -z with +y up,
a box pixel filter one pixel wide (pseq render's), direct light only (a
convex sphere has no other). The world is the add-on's (world.py: +90°
about Z, Linear interpolation), so Cycles reads the same bilinear latlong
pseq's single mode does. The sphere is a UV sphere fine enough (512 x 256
faces, smooth) that its facets move no normal by more than 1e-4 rad.
Cycles' defaults stand for everything that decides its noise: the world's
importance map (automatic resolution), MIS, its sampling pattern."""
import argparse
import sys

import bpy

args = argparse.ArgumentParser()
args.add_argument("--tools", required=True)
args.add_argument("--world", required=True)
args.add_argument("--out", required=True)
args.add_argument("--samples", type=int, default=64)
args.add_argument("--px", type=int, default=64)
args.add_argument("--view", type=float, default=0.12)
args.add_argument("--radius", type=float, default=0.05)
args.add_argument("--seeds", type=int, default=1)
a = args.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])

sys.path.insert(0, a.tools)
import probeseq_blender.axes as axes  # noqa: E402  (from --tools)
import probeseq_blender.world as world  # noqa: E402

scene = bpy.context.scene
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)
render = scene.render
render.engine = "CYCLES"
cy = scene.cycles
cy.device = "CPU"
cy.samples = a.samples
cy.use_adaptive_sampling = False  # equal samples in every pixel
cy.use_denoising = False
cy.max_bounces = 0
cy.pixel_filter_type = "BOX"
cy.filter_width = 1.0
render.film_transparent = True
render.resolution_x = render.resolution_y = a.px
render.resolution_percentage = 100
render.image_settings.file_format = "OPEN_EXR"
render.image_settings.color_depth = "32"

m = bpy.data.materials.new("white")
m.use_nodes = True
nodes = m.node_tree.nodes
nodes.clear()
d = nodes.new("ShaderNodeBsdfDiffuse")
d.inputs["Color"].default_value = (0.75, 0.75, 0.75, 1.0)
d.inputs["Roughness"].default_value = 0.0  # Lambert
out = nodes.new("ShaderNodeOutputMaterial")
m.node_tree.links.new(d.outputs["BSDF"], out.inputs["Surface"])

bpy.ops.mesh.primitive_uv_sphere_add(segments=512, ring_count=256, radius=a.radius, location=(0, 0, 0))
bpy.ops.object.shade_smooth()
bpy.context.view_layer.objects.active.data.materials.append(m)

cam = bpy.data.cameras.new("camera")
cam.type = "ORTHO"
cam.ortho_scale = a.view
cam.clip_start, cam.clip_end = 0.01, 10
cam_obj = bpy.data.objects.new("camera", cam)
scene.collection.objects.link(cam_obj)
scene.camera = cam_obj
# probeseq's camera looks down -z with +y up, as Blender's own camera does in
# its local frame: the y-up to z-up turn stands it in Blender's world
cam_obj.location = axes.to_blender((0, 0, 1))
cam_obj.rotation_euler = axes.Y_UP_TO_Z_UP_EULER

world.build(scene, world.load_image(a.world))
render.use_file_extension = False
for seed in range(1, a.seeds + 1):
    cy.seed = seed
    render.filepath = f"{a.out}.{seed}.exr"
    bpy.ops.render.render(write_still=True)
    print(f"noise_sphere.py: wrote {render.filepath}, {a.samples} samples, world map "
          f"{scene.world.cycles.sampling_method}")
