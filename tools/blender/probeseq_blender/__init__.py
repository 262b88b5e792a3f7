"""probeseq for Blender: light probe sequences (Unger, Gustavson, Ynnerman
2007) in a scene, from what `pseq export` writes (README, "Blender").

File > Import > probeseq:
  - Probe per frame (Fig. 7): the world switched every frame to the probe
    nearest the active object (probe_per_frame.py).
  - Lights + far field: compact sources as point lights, the rest as the
    world (lights.py), Cycles' stand-in for environment1D.
  - Lighting volume: `pseq export vdb --lighting` as a Volume object along
    the path (lighting_volume.py).
  - Far-field bake (.pseq): the far field's irradiance, environment1D at each
    vertex of the selected static diffuse objects, as a colour attribute
    their materials emit (bake.py; needs the probeseq Python package).
Scripts can call the modules' functions directly. No bpy import happens in
axes.py and lights_file.py."""

bl_info = {
    "name": "probeseq",
    "author": "probeseq",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Import > probeseq",
    "description": "Light probe sequences: probe per frame, compact sources as lights, lighting volumes",
    "category": "Import-Export",
}

import os

import bpy
from bpy.props import BoolProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from . import bake, lighting_volume, lights, lights_file, probe_per_frame


# What the importers raise for bad input: reported in one line, nothing made.
INPUT_ERRORS = (lights_file.LightsFileError, OSError, ValueError, RuntimeError)


class _Importer(ImportHelper):
    """Shared by the importers: `run` does the work and returns the report;
    bad input becomes one error line and a cancelled operator."""
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        try:
            message = self.run(context)
        except INPUT_ERRORS as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, message)
        return {"FINISHED"}


class IMPORT_OT_probeseq_probe_per_frame(bpy.types.Operator, _Importer):
    """World switched every frame to the probe nearest the active object (pseq export lights JSON + exported probes)"""
    bl_idname = "import_scene.probeseq_probe_per_frame"
    bl_label = "probeseq probe per frame"
    filter_glob: StringProperty(default="*.json", options={"HIDDEN"})
    pattern: StringProperty(name="Probes", description="printf pattern of the probes written by "
                            "pseq export exr --volume (relative to the JSON's folder)", default="probe.%04d.exr")
    target: StringProperty(name="Object", description="follow this object (default: the active one)")
    strength: FloatProperty(name="Strength", default=1.0, min=0.0)

    def run(self, context):
        data = lights_file.load(self.filepath)
        target = bpy.data.objects.get(self.target) if self.target else context.active_object
        if target is None:
            raise ValueError(f"no object {self.target!r} to follow" if self.target else "no active object to follow")
        pattern = os.path.join(os.path.dirname(os.path.abspath(self.filepath)), self.pattern)
        chosen = probe_per_frame.setup(context.scene, target, data, pattern, self.strength)
        return f"{len(set(chosen))} probes over {len(chosen)} frames follow {target.name}"


class IMPORT_OT_probeseq_lights(bpy.types.Operator, _Importer):
    """Compact sources as point lights and the far field as the world (pseq export lights --world)"""
    bl_idname = "import_scene.probeseq_lights"
    bl_label = "probeseq lights + far field"
    filter_glob: StringProperty(default="*.json", options={"HIDDEN"})

    def run(self, context):
        data = lights_file.load(self.filepath)
        made = lights.add(context.scene, data)
        return f"{len(made)} point lights" + (", far-field world" if data.get("world") else "")


class IMPORT_OT_probeseq_lighting_volume(bpy.types.Operator, _Importer):
    """pseq export vdb --lighting as a Volume object along the path, showing irradiance"""
    bl_idname = "import_scene.probeseq_lighting_volume"
    bl_label = "probeseq lighting volume"
    filter_glob: StringProperty(default="*.vdb", options={"HIDDEN"})
    scale: FloatProperty(name="Emission scale", default=1.0, min=0.0)
    density: FloatProperty(name="Density", description="constant density per metre; 0: the file's density grid "
                           "(pseq export vdb --density) if it has one, else none", default=0.0, min=0.0)

    def run(self, context):
        obj = lighting_volume.add(context.scene, self.filepath, self.scale, self.density)
        return f"{obj.name}: lighting volume along the path"


class IMPORT_OT_probeseq_far_field_bake(bpy.types.Operator, _Importer):
    """Bake environment1D's far field and sources' tint into the selected static diffuse objects' vertices"""
    bl_idname = "import_scene.probeseq_far_field_bake"
    bl_label = "probeseq far-field bake (selected)"
    filter_glob: StringProperty(default="*.pseq", options={"HIDDEN"})
    lights: StringProperty(name="Lights", description="the pseq export lights JSON whose sources are Blender "
                           "lights (their images are left out of the bake)")
    directions: IntProperty(name="Directions", description="hemisphere directions per vertex", default=256,
                            min=1, max=65536)
    source_directions: IntProperty(name="Source directions", description="directions per vertex inside each "
                                   "source's cone (its tint)", default=1024, min=16, max=65536)
    lights_others: BoolProperty(name="Emission lights others", description="other surfaces see the baked far "
                                "field (its first bounce); off: only the camera does", default=True)

    def run(self, context):
        sources = lights_file.load(self.lights)["sources"] if self.lights else []
        try:
            count, left = bake.bake(context.scene, context.selected_objects, self.filepath, sources, self.directions,
                                    self.source_directions, self.lights_others)
        except ImportError as e:
            raise RuntimeError(f"the far-field bake needs the probeseq Python package (README, 'Python'): {e}")
        return f"{count} vertices baked ({100 * left:.2f} % of directions left to the {len(sources)} lights)"


classes = (IMPORT_OT_probeseq_probe_per_frame, IMPORT_OT_probeseq_lights, IMPORT_OT_probeseq_lighting_volume,
           IMPORT_OT_probeseq_far_field_bake)


def menu(self, context):
    for c in classes:
        self.layout.operator(c.bl_idname, text=c.bl_label)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.TOPBAR_MT_file_import.append(menu)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu)
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
