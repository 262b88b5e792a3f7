# tools/blender/blender.mk: the Blender add-on (README, "Blender").
# `make blender-addon` builds probeseq_blender.zip, installable in Blender
# 3.4+ (Edit > Preferences > Add-ons > Install...). Tests: tests/blender.mk.
BLENDER_ADDON_FILES = \
	tools/blender/probeseq_blender/__init__.py \
	tools/blender/probeseq_blender/axes.py \
	tools/blender/probeseq_blender/lights_file.py \
	tools/blender/probeseq_blender/world.py \
	tools/blender/probeseq_blender/probe_per_frame.py \
	tools/blender/probeseq_blender/lights.py \
	tools/blender/probeseq_blender/lighting_volume.py \
	tools/blender/probeseq_blender/far_field.py \
	tools/blender/probeseq_blender/bake.py
EXTRA_DIST += tools/blender/make-zip.sh $(BLENDER_ADDON_FILES)
probeseq_blender.zip: $(srcdir)/tools/blender/make-zip.sh $(BLENDER_ADDON_FILES:%=$(srcdir)/%)
	$(AM_V_GEN)$(SHELL) $(srcdir)/tools/blender/make-zip.sh $@
blender-addon: probeseq_blender.zip
.PHONY: blender-addon
CLEANFILES += probeseq_blender.zip
