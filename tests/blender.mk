# tests/blender.mk: `pseq export lights` (export-lights.sh) and the Blender
# add-on (tools/blender/), rendered headless with Cycles and compared with
# `pseq render` (skipped, 77, without blender).
TESTS += \
	tests/blender/far-field.sh \
	tests/blender/export-lights.sh \
	tests/blender/probe-per-frame.sh \
	tests/blender/lighting-volume.sh \
	tests/blender/lights.sh
EXTRA_DIST += \
	tests/blender/common.sh \
	tests/blender/blender_scene.py \
	tests/blender/compare.py \
	tests/blender/check_volume.py \
	tests/blender/far_field.py \
	tests/blender/far-field.sh \
	tests/blender/export-lights.sh \
	tests/blender/probe-per-frame.sh \
	tests/blender/lighting-volume.sh \
	tests/blender/lights.sh
