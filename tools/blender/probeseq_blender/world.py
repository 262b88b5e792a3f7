"""world.py — the world shader that shows a probeseq latlong to Cycles and
EEVEE: Texture Coordinate (Generated: the world direction) -> Mapping
(+90° about Z, axes.py) -> Environment Texture -> Background."""
import math

import bpy

from . import axes


def build(scene, image, strength=1.0):
    """Give `scene` a world that shows `image` (a bpy image) lit at
    `strength`; returns the Environment Texture node."""
    world = bpy.data.worlds.new("probeseq world")
    world.use_nodes = True
    nodes, links = world.node_tree.nodes, world.node_tree.links
    nodes.clear()
    coords = nodes.new("ShaderNodeTexCoord")
    mapping = nodes.new("ShaderNodeMapping")
    mapping.vector_type = "VECTOR"
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, math.radians(axes.WORLD_MAPPING_Z_DEG))
    env = nodes.new("ShaderNodeTexEnvironment")
    env.name = env.label = "probeseq probe"
    env.image = image
    env.projection = "EQUIRECTANGULAR"
    env.interpolation = "Linear"
    background = nodes.new("ShaderNodeBackground")
    background.inputs["Strength"].default_value = strength
    output = nodes.new("ShaderNodeOutputWorld")
    links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
    links.new(mapping.outputs["Vector"], env.inputs["Vector"])
    links.new(env.outputs["Color"], background.inputs["Color"])
    links.new(background.outputs["Background"], output.inputs["Surface"])
    for i, node in enumerate((coords, mapping, env, background, output)):
        node.location = (300 * i - 600, 0)
    scene.world = world
    return env


def load_image(path):
    """A linear (non-colour) float image, as the probes' radiance is."""
    image = bpy.data.images.load(path, check_existing=False)
    image.colorspace_settings.name = "Linear"
    return image
