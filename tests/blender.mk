# tests/blender.mk: the Blender add-on (tools/blender/), rendered headless
# with Cycles and compared with `pseq render` (skipped, 77, without blender).
TESTS += \
	tests/blender/probe-per-frame.sh \
	tests/blender/lighting-volume.sh \
	tests/blender/lights.sh
EXTRA_DIST += \
	tests/blender/common.sh \
	tests/blender/blender_scene.py \
	tests/blender/compare.py \
	tests/blender/check_volume.py \
	tests/blender/probe-per-frame.sh \
	tests/blender/lighting-volume.sh \
	tests/blender/lights.sh \
	tools/blender/make-zip.sh \
	tools/blender/probeseq_blender/__init__.py \
	tools/blender/probeseq_blender/axes.py \
	tools/blender/probeseq_blender/lights_file.py \
	tools/blender/probeseq_blender/world.py \
	tools/blender/probeseq_blender/probe_per_frame.py \
	tools/blender/probeseq_blender/lights.py \
	tools/blender/probeseq_blender/lighting_volume.py
