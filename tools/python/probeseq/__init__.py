"""probeseq — light probe sequences in Python, over the project's C libraries
(libpseq for the container, the module pseq-python for environment1D and
environment3D) through ctypes; no second implementation of the format (spec/format.md).

    import probeseq
    with probeseq.open("session.pseq") as f:
        volume = f.volume()                      # (slices, H, W, 3), mapped
        env = probeseq.env1d(volume, "reprojected")
        rgb = env(points, directions)            # (N, 3) float32
        light = probeseq.env3d(f.probe_set())    # environment3D, probes anywhere

Reading: open(path) → File (records, session, cameras, calibrations,
tracking, provenance, gaps, probes, raw_frames, exposure_stacks, volumes,
probe_sets, verify()). Lookups: env1d(volume, mode), env3d(probe_set).
Writing: create(path) → Writer.
Errors: ProbeseqError (code, message, path). The catalogue of archived
sessions, when built, is the submodule probeseq.archive.
"""
from . import errors
from ._lib import pseq as _pseq, text as _text
from .container import File, VerifyReport, open, verify
from .env import Env1D, env1d
from .env3d import Env3D, env3d
from .errors import ProbeseqError
from .records import Calibration, Camera, ExposureStack, Gap, Probe, RawFrame, Record, SphereView
from .volume import ProbeSet, Volume
from .writer import Writer, create

__version__ = _text(_pseq.pseq_version_string())

__all__ = ["open", "verify", "create", "env1d", "env3d", "File", "Writer", "Env1D", "Env3D", "Volume", "ProbeSet", "VerifyReport", "Record",
           "Camera", "Calibration", "RawFrame", "ExposureStack", "Probe", "Gap", "SphereView", "ProbeseqError",
           "errors"]
