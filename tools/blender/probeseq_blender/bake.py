"""bake.py — the path's variation that point lights and one world cannot
carry, put where it can be: the far field's irradiance at each vertex of
static diffuse objects, computed with environment1D (far_field.py, through
the probeseq Python package's batch lookup), stored as the colour
attributes ATTRIBUTE and TINT and shown by their materials. Run it after the
lights import (lights.py): a world made later would light diffuse surfaces
again.

The scheme, so that nothing lights a surface twice (README, "Blender"):
  - point lights (lights.py) light every surface through its BSDF, with
    Cycles' shadows, as before;
  - the far field reaches baked objects only through the bake: each baked
    material gains Emission = albedo × E / π (the radiance a Lambertian
    surface of that albedo sends under irradiance E), added to its BSDF;
    by default other surfaces see it (the far field's first bounce), or
    only the camera (lights_others off: for direct light alone);
  - the point lights' strength follows environment1D's view of the
    sources along the path: the BSDF's colour is multiplied by the
    per-vertex TINT (far_field.source_tint);
  - the world stops lighting diffuse surfaces (its Diffuse ray visibility
    off), so the far-field world and the bake cannot both light one
    object. The camera and glossy rays still see the world.
E (ATTRIBUTE) is baked with the scene's occlusion (a BVH over every mesh in
the scene), so the floor under a ball is as dark as the ball makes it.

What it cannot do: objects that move or deform (the bake is for one pose),
glossy or transmissive light from the far field (those see the one world),
surfaces whose detail is finer than their vertices (subdivide first), and
unbaked diffuse objects get no far field at all once a bake turned the
world's diffuse visibility off."""
import math

import bpy
import numpy as np
from mathutils.bvhtree import BVHTree

from . import far_field

ATTRIBUTE = "probeseq_far_irradiance"
TINT = "probeseq_source_tint"
EMISSION_LABEL = "probeseq far field"


def _bvh(scene, depsgraph):
    """One BVH over every visible mesh in world space."""
    verts, polys = [], []
    for obj in scene.objects:
        if obj.type != "MESH" or obj.hide_render:
            continue
        ev = obj.evaluated_get(depsgraph)
        mesh = ev.to_mesh()
        base = len(verts)
        mw = ev.matrix_world
        verts.extend(mw @ v.co for v in mesh.vertices)
        polys.extend([base + i for i in p.vertices] for p in mesh.polygons)
        ev.to_mesh_clear()
    return BVHTree.FromPolygons(verts, polys) if polys else None


def _visible(tree, offset):
    """visible(P, d) for far_field.irradiance: points and directions in
    probeseq's frame, rays cast in Blender's from P moved `offset` along d."""
    def visible(P, d):
        if tree is None:
            return np.ones(len(P), dtype=bool)
        Pb = np.stack([P[:, 0], -P[:, 2], P[:, 1]], axis=1)  # axes.to_blender
        db = np.stack([d[:, 0], -d[:, 2], d[:, 1]], axis=1)
        Pb = Pb + offset * db
        cast = tree.ray_cast
        return np.fromiter((cast(p, q)[0] is None for p, q in zip(Pb.tolist(), db.tolist())), dtype=bool,
                           count=len(P))
    return visible


def vertices(obj, depsgraph):
    """World positions and unit vertex normals (Blender frame, N×3 each)."""
    ev = obj.evaluated_get(depsgraph)
    mesh = ev.to_mesh()
    n = len(mesh.vertices)
    co, no = np.empty(n * 3), np.empty(n * 3)
    mesh.vertices.foreach_get("co", co)
    mesh.vertices.foreach_get("normal", no)
    ev.to_mesh_clear()
    mw = np.array(ev.matrix_world)
    co = co.reshape(n, 3) @ mw[:3, :3].T + mw[:3, 3]
    normal_matrix = np.array(ev.matrix_world.to_3x3().inverted_safe().transposed())
    no = no.reshape(n, 3) @ normal_matrix.T
    no /= np.maximum(np.linalg.norm(no, axis=1), 1e-30)[:, None]
    return co, no


def _store(mesh, name, rgb):
    """rgb (N×3) as the float colour attribute `name` of the mesh's points."""
    if name in mesh.color_attributes:
        mesh.color_attributes.remove(mesh.color_attributes[name])
    attr = mesh.color_attributes.new(name, "FLOAT_COLOR", "POINT")
    rgba = np.ones((len(rgb), 4), dtype=np.float32)
    rgba[:, :3] = rgb
    attr.data.foreach_set("color", rgba.ravel())


def _surface_bsdf(material):
    """The active output node and the Diffuse or Principled BSDF feeding
    its Surface (None for anything else)."""
    for node in material.node_tree.nodes:
        if node.type == "OUTPUT_MATERIAL" and node.is_active_output:
            links = node.inputs["Surface"].links
            bsdf = links[0].from_node if links else None
            return node, bsdf if bsdf is not None and bsdf.type in ("BSDF_DIFFUSE", "BSDF_PRINCIPLED") else None
    return None, None


def _shaded(material):
    """Has shade() already made this material show the bake?"""
    return any(n.label == EMISSION_LABEL for n in material.node_tree.nodes)


def _albedo_times(tree, colour, name, location):
    """A Multiply node: what feeds socket `colour` (its link or its value)
    times the colour attribute `name`; returns the node."""
    attribute = tree.nodes.new("ShaderNodeAttribute")
    attribute.attribute_type = "GEOMETRY"
    attribute.attribute_name = name
    multiply = tree.nodes.new("ShaderNodeMixRGB")
    multiply.blend_type = "MULTIPLY"
    multiply.inputs["Fac"].default_value = 1.0
    if colour.links:
        tree.links.new(colour.links[0].from_socket, multiply.inputs["Color1"])
    else:
        multiply.inputs["Color1"].default_value = colour.default_value
    tree.links.new(attribute.outputs["Color"], multiply.inputs["Color2"])
    attribute.location = (location[0] - 200, location[1])
    multiply.location = location
    return multiply


def shade(material, lights_others=True):
    """Make a material show the bake (once): Emission = albedo × E / π
    added to its BSDF (E the ATTRIBUTE colour), and the BSDF's colour
    multiplied by the TINT colour. The albedo is whatever feeds its Diffuse
    or Principled BSDF's colour (a texture keeps working)."""
    if not material.use_nodes:
        material.use_nodes = True
    tree = material.node_tree
    if _shaded(material):
        return
    output, bsdf = _surface_bsdf(material)
    if bsdf is None:
        raise ValueError(f"material {material.name!r}: the bake needs a Diffuse or Principled BSDF on the output")
    colour = bsdf.inputs["Color" if bsdf.type == "BSDF_DIFFUSE" else "Base Color"]
    x, y = bsdf.location
    far = _albedo_times(tree, colour, ATTRIBUTE, (x, y - 300))
    emission = tree.nodes.new("ShaderNodeEmission")
    emission.label = EMISSION_LABEL
    emission.inputs["Strength"].default_value = 1.0 / math.pi
    emission.location = (x + 200, y - 300)
    tree.links.new(far.outputs["Color"], emission.inputs["Color"])
    if not lights_others:
        # seen by camera rays only: no light for other surfaces (a comparison
        # with direct light alone, pseq render's max_depth 1)
        path = tree.nodes.new("ShaderNodeLightPath")
        strength = tree.nodes.new("ShaderNodeMath")
        strength.operation = "MULTIPLY"
        strength.inputs[1].default_value = 1.0 / math.pi
        path.location, strength.location = (x - 200, y - 550), (x, y - 550)
        tree.links.new(path.outputs["Is Camera Ray"], strength.inputs[0])
        tree.links.new(strength.outputs[0], emission.inputs["Strength"])
    # the lamps' light through the BSDF, scaled to what environment1D shows
    # of the sources here (far_field.source_tint)
    tinted = _albedo_times(tree, colour, TINT, (x - 250, y))
    tree.links.new(tinted.outputs["Color"], colour)
    add = tree.nodes.new("ShaderNodeAddShader")
    add.location = (x + 300, y)
    tree.links.new(bsdf.outputs[0], add.inputs[0])
    tree.links.new(emission.outputs["Emission"], add.inputs[1])
    tree.links.new(add.outputs["Shader"], output.inputs["Surface"])
    # not sampled as a light (that would only add noise to the lamps'
    # direct light); with lights_others, rays that meet the surface still
    # take its emission, even at Cycles' max_bounces 0 (measured: 3 % more
    # light on the floor by the ball than pseq render's max_depth 1)
    material.cycles.sample_as_light = False


def bake(scene, objects, volume_path, sources=(), directions=256, source_directions=1024, lights_others=True,
         offset=1e-4):
    """Bake the far field's irradiance into ATTRIBUTE of each mesh in
    `objects`, shade their materials and turn the world's diffuse visibility
    off. sources: `pseq export lights` sources (y-up); directions per vertex
    for the far field and inside each source's cone (far_field.py);
    lights_others: the emission lights other surfaces too (their first
    bounce of the far field, right for renders with bounces) or only shows
    to the camera. Returns
    (vertices baked, share of directions left out for the sources)."""
    import probeseq  # the package (README, "Python"); only the bake needs it

    depsgraph = bpy.context.evaluated_depsgraph_get()
    meshes = [o for o in objects if o.type == "MESH"]
    if not meshes:
        raise ValueError("no mesh objects to bake")
    for obj in meshes:  # before anything changes: every baked object must show the bake
        materials = [slot.material for slot in obj.material_slots if slot.material]
        if not materials:
            raise ValueError(f"object {obj.name!r} has no material to show the bake")
        for m in materials:
            if m.use_nodes and not _shaded(m) and _surface_bsdf(m)[1] is None:
                raise ValueError(f"material {m.name!r} of {obj.name!r}: the bake needs a Diffuse or Principled "
                                 "BSDF on the output")
    try:  # the library's one-line message, as the other importers' errors
        with probeseq.open(volume_path) as f:
            v = f.volume()
            texel = math.sqrt(4 * math.pi / (v.width * v.height))
        env = probeseq.env1d(volume_path, "reprojected")
    except probeseq.ProbeseqError as e:
        raise RuntimeError(str(e)) from None
    tree = _bvh(scene, depsgraph)
    count, left = 0, 0.0
    try:
        for obj in meshes:
            co, no = vertices(obj, depsgraph)
            P = np.stack([co[:, 0], co[:, 2], -co[:, 1]], axis=1)  # axes.from_blender
            n = np.stack([no[:, 0], no[:, 2], -no[:, 1]], axis=1)
            E, share = far_field.irradiance(P, n, env.lookup, _visible(tree, offset), sources, 2 * texel, directions,
                                            viewpoint=env.apparent_viewpoint)
            k = far_field.source_tint(P, n, env.lookup, sources, 2 * texel, env.apparent_viewpoint,
                                      source_directions, chunk=256)
            for name, value in ((ATTRIBUTE, E), (TINT, k)):
                _store(obj.data, name, value)
            for slot in obj.material_slots:
                if slot.material:
                    shade(slot.material, lights_others)
            count += len(E)
            left += share * len(E)
    finally:
        env.close()
    if scene.world:
        scene.world.cycles_visibility.diffuse = False
    return count, left / max(1, count)

