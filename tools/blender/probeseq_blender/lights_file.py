"""lights_file.py — reading `pseq export lights` JSON (README, "Blender"):
the volume's axis and slices, the compact sources and the far-field world.
No bpy here, so it can be used and tested outside Blender."""
import json
import os


class LightsFileError(Exception):
    pass


def load(path):
    """The parsed file; LightsFileError naming the file for anything else."""
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        raise LightsFileError(f"{path}: {e}") from None
    if not isinstance(data, dict) or data.get("probeseq_lights") != 1:
        raise LightsFileError(f"{path}: not a 'pseq export lights' file (no \"probeseq_lights\": 1)")
    if data.get("up") != "y":
        raise LightsFileError(f"{path}: unknown up axis {data.get('up')!r} (expected \"y\")")
    for key in ("axis", "slices", "sources"):
        if key not in data:
            raise LightsFileError(f"{path}: no \"{key}\"")
    if not data["slices"]:
        raise LightsFileError(f"{path}: no slices")
    if "world" in data:
        data["world"] = os.path.join(os.path.dirname(os.path.abspath(path)), data["world"])
    return data


def nearest_slice(data, point_yup):
    """The slice the renderer's single mode uses for a point: the one whose
    z is nearest the point's projection on the axis (render/env1d.c,
    pseq_env1d_probe_at)."""
    o, d = data["axis"]["origin"], data["axis"]["direction"]
    a = sum((point_yup[i] - o[i]) * d[i] for i in range(3))
    slices = data["slices"]
    return min(range(len(slices)), key=lambda k: abs(slices[k]["z"] - a))
