"""lighting_volume.py — `pseq export vdb --lighting` grids as a Volume
object: the file stays y-up (as Houdini expects) and the object is turned
+90° about X into Blender's z-up world, so the grid lies along the capture
path instead of standing on end.

The file holds `color` (irradiance, ¼∫L dω) and `sh_0`..`sh_8`, and with
`pseq export vdb --density D` a float grid `density` (D in every active
voxel); without one, Blender's default volume material (a Principled Volume
reading the attribute "density") renders nothing. The material made here
shows the irradiance: an Attribute node on `color` drives a Principled
Volume's emission (times `scale`). Its density is the file's `density` grid
when there is one and no constant is asked for, else the constant `density`
(0 by default without a grid: a pure glow that leaves the scene's light
alone).

Cycles shows a grid's voxel i at index-space i + ½ where OpenVDB (and
`pseq export vdb`, and Houdini) put its centre at i: measured in Blender
3.4, a lighting volume seen from above matched the grid's own column sums
(pyopenvdb) to 29 % left as it was and to 7 % moved back by half a voxel
(tests/blender/lighting-volume.sh). The object is moved back by that half
voxel along the grid's own axes, before the turn."""
import os

import bpy
import mathutils

from . import axes


def material(scale=1.0, density=0.0, density_grid=False):
    """density_grid: take the density from the file's `density` grid
    (Density 1 × the attribute), unless a constant density > 0 is given."""
    m = bpy.data.materials.new("probeseq irradiance")
    m.use_nodes = True
    nodes, links = m.node_tree.nodes, m.node_tree.links
    nodes.clear()
    attribute = nodes.new("ShaderNodeAttribute")
    attribute.attribute_name = "color"
    attribute.attribute_type = "GEOMETRY"
    volume = nodes.new("ShaderNodeVolumePrincipled")
    use_grid = density_grid and not density > 0
    volume.inputs["Density"].default_value = 1.0 if use_grid else density
    # an empty attribute name makes the density the constant itself; a
    # missing grid named here would read as 0
    volume.inputs["Density Attribute"].default_value = "density" if use_grid else ""
    volume.inputs["Emission Strength"].default_value = scale
    output = nodes.new("ShaderNodeOutputMaterial")
    links.new(attribute.outputs["Color"], volume.inputs["Emission Color"])
    links.new(volume.outputs["Volume"], output.inputs["Volume"])
    for i, node in enumerate((attribute, volume, output)):
        node.location = (300 * i - 300, 0)
    return m


def add(scene, path, scale=1.0, density=0.0, collection=None):
    """The Volume object for the VDB at `path`; OSError naming it when the
    file is missing or holds no `color` grid."""
    if not os.path.exists(path):
        raise OSError(f"{path}: no such file")
    collection = collection or scene.collection
    data = bpy.data.volumes.new(os.path.basename(path))
    data.filepath = path
    data.grids.load()
    if "color" not in [g.name for g in data.grids]:
        names = ", ".join(g.name for g in data.grids) or "none"
        raise OSError(f"{path}: no 'color' grid (grids: {names}); write it with pseq export vdb --lighting")
    obj = bpy.data.objects.new(data.name, data)
    index_to_object = data.grids["color"].matrix_object
    half_voxel = index_to_object.to_3x3() @ mathutils.Vector((0.5, 0.5, 0.5))
    obj.matrix_world = (mathutils.Euler(axes.Y_UP_TO_Z_UP_EULER).to_matrix().to_4x4()
                        @ mathutils.Matrix.Translation(-half_voxel))
    data.materials.append(material(scale, density, "density" in [g.name for g in data.grids]))
    collection.objects.link(obj)
    return obj
