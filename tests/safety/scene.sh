# scene.sh — sourced by the safety tests: write_scene FILE LIGHT WxH SAMPLES
# writes a render scene (spec/scene.md) of one diffuse sphere lit by the
# container LIGHT.
write_scene() {
  cat > "$1" <<JSON
{ "probeseq_render": 1,
  "camera": { "type": "perspective", "fov": 50, "position": [0.7, 0.3, 0], "look_at": [0, 0, 0], "up": [0, 1, 0],
              "width": ${3%x*}, "height": ${3#*x} },
  "light": { "file": "$2", "mode": "reprojected" },
  "materials": { "white": { "type": "diffuse", "color": [0.7, 0.7, 0.7] } },
  "objects": [ { "type": "sphere", "center": [0, 0, 0], "radius": 0.05, "material": "white" } ],
  "render": { "samples": $4 } }
JSON
}
