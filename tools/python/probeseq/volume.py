"""The probe volume I(φ, θ, z) of a container (spec/format.md §6.8, §6.10):
a plain volume stored uncompressed is a read-only numpy view of the mapped
file, no copy (its .base is the mmap); a compressed or wavelet-coded one is
decoded into an array the object owns."""
import ctypes as C
import os

import numpy as np

from . import _structs as S
from ._lib import pseq, text
from .errors import LIMIT, UNSUPPORTED, ProbeseqError
from .records import PIXEL_DTYPES, SphereView, copy_array, mapping_name, pixel_type_name


def _physical_memory():
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError):
        return None


class Volume:
    """One volume record. Attributes: mapping, width, height, channels,
    pixel_type (as stored or, coded, as meant), count, z (metres along the
    axis, per slice), entries (structured: z, frame, position, orientation),
    axis_origin, axis_direction, sphere, pixels (count, height, width,
    channels), mapped (True: pixels are the file's bytes), coded, error
    (coded: the encoder's relative RMSE), ordinal (which plain volume of the
    file it is, as pseq_env_volume_open counts; None for a coded one)."""

    def __init__(self, file, record, geometry, pixels, mapped, coded=False, error=float("nan"), ordinal=None):
        g = geometry
        self.file, self.record, self.ordinal = file, record, ordinal
        self.path = file.path
        self.mapping = mapping_name(g.mapping)
        self.width, self.height, self.channels, self.count = g.width, g.height, g.channels, g.count
        self.pixel_type = pixel_type_name(g.pixel_type)
        self.axis_origin = np.array(g.axis_origin[:])
        self.axis_direction = np.array(g.axis_direction[:])
        self.sphere = SphereView.from_c(g.sphere)
        self.entries = copy_array(g.entries, S.VOLUME_ENTRY_DTYPE, (g.count,))
        self.z = self.entries["z"].copy()
        self.pixels, self.mapped, self.coded, self.error = pixels, mapped, coded, error

    def __repr__(self):
        how = "mapped" if self.mapped else ("decoded, wavelet" if self.coded else "decoded")
        return (f"<probeseq.Volume {self.count} slices {self.width}x{self.height} {self.mapping} "
                f"{self.pixel_type}, {how}>")


class ProbeSet(Volume):
    """A probe-set record (spec/format.md §6.12): a volume's payload whose
    probes lie anywhere (entries' positions and orientations), for
    environment3D (probeseq.env3d). Same attributes as Volume; z is each
    position's coordinate along the set's principal axis (non-decreasing),
    ordinal counts probe sets as pseq_env3d_open does."""

    def __repr__(self):
        return (f"<probeseq.ProbeSet {self.count} probes {self.width}x{self.height} {self.mapping} "
                f"{self.pixel_type}, {'mapped' if self.mapped else 'decoded'}>")


def plain_volume(file, record, payload, ordinal, probe_set=False):
    """A volume record (pseq_volume_t), or with probe_set a probe-set record
    (the same layout, parsed by pseq_parse_probe_set): mapped in place when
    it is stored uncompressed, else copied out of the payload the reader
    decoded."""
    v = S.Volume()
    parse, Kind = (pseq.pseq_parse_probe_set, ProbeSet) if probe_set else (pseq.pseq_parse_volume, Volume)
    file._check_parse(parse(C.byref(payload), C.byref(v)), record)
    shape = (v.count, v.height, v.width, v.channels)
    dtype = PIXEL_DTYPES.get(v.pixel_type)
    if dtype is None:
        raise ProbeseqError(UNSUPPORTED, f"record {record.index}: volume pixel type "
                            f"{pixel_type_name(v.pixel_type)}: numpy views need half or float", file.path)
    if not payload.owned and file._map is not None:
        offset = v.pixels - file._address
        pixels = np.ndarray(shape, dtype, buffer=file._map, offset=offset)
        return Kind(file, record, v, pixels, True, ordinal=ordinal)
    return Kind(file, record, v, copy_array(v.pixels, dtype, shape), False, ordinal=ordinal)


def coded_volume(file, record, payload, max_bytes):
    """A volume-coded record decoded, block by block, by libpseq's wavelet
    codec (pseq_codec.h; spec/format.md §6.10.1) into float32 slices; the
    size is checked against the reader's record limit and this machine's
    memory before anything is allocated."""
    cv = S.VolumeCoded()
    file._check_parse(pseq.pseq_parse_volume_coded(C.byref(payload), C.byref(cv)), record)
    g = cv.volume
    shape = (g.count, g.height, g.width, g.channels)
    floats = int(np.prod(shape, dtype=np.uint64))
    need, memory = 4 * floats, _physical_memory()
    limit = min(max_bytes, memory or max_bytes)
    if need > limit:
        raise ProbeseqError(LIMIT, f"record {record.index}: the decoded volume would take {need} bytes, more "
                            f"than the limit of {limit}", file.path)
    pixels = np.empty(shape, np.float32)
    # pseq_parse_volume_coded checked the codec and that the blocks cover
    # the slices in order and lie inside the data, so each decodes into
    # its own slices.
    blocks = copy_array(cv.blocks, S.VOLUME_BLOCK_DTYPE, (cv.block_count,))
    for b, block in enumerate(blocks):
        first, count = int(block["first_slice"]), int(block["slice_count"])
        rc = pseq.pseq_wavelet_decode((cv.data or 0) + int(block["offset"]), int(block["size"]), g.width,
                                      g.height, g.channels, count, pixels[first:first + count].ctypes.data)
        if rc:
            raise ProbeseqError(rc, f"record {record.index} (volume-coded): block {b} (slices {first}-"
                                f"{first + count - 1}): {text(pseq.pseq_strerror(rc))}", file.path)
    return Volume(file, record, g, pixels, False, coded=True, error=cv.error)

