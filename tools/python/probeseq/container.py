"""probeseq.open(path): a container read through libpseq (libformat/pseq.h).
The file is mapped read-only by Python's mmap and handed to
pseq_reader_open_memory, so that mapped payloads (the probe volume) become
numpy views whose .base is that mapping."""
import ctypes as C
import mmap
import os

import numpy as np

from . import _structs as S
from ._lib import Closing, check, pseq, text
from .errors import IO, NOT_FOUND, ProbeseqError
from .records import (MAP_SPHERE_VIEW, Calibration, Camera, ExposureStack, Gap, Probe, RawFrame, Record, SphereView,
                      tracking_from_c, tracking_uncertainty_from_c)
from .volume import coded_volume, plain_volume

# Record kinds (libformat/pseq.h, part of the format).
SESSION, CAMERA, CALIBRATION, RAW_FRAME, EXPOSURE_STACK, TRACKING, PROBE, VOLUME, PROVENANCE, GAP, \
    VOLUME_CODED = range(1, 12)
PROBE_SET, TRACKING_UNCERTAINTY = 13, 15
OPEN_SCAN, OPEN_NO_VERIFY = 0x1, 0x2
DEFAULT_MAX_RECORD_BYTES = 64 << 30  # pseq_init_t's default


def make_init(max_record_bytes=0, max_records=0, max_image_side=0, max_items=0):
    """A pseq_init_t with the given limits (0: the library's defaults)."""
    return S.Init(C.sizeof(S.Init), None, None, None, max_record_bytes, max_records, max_image_side, max_items)


class _Lazy:
    """A sequence whose items are read from the file when asked for."""

    def __init__(self, records, read):
        self._records, self._read = records, read

    def __len__(self):
        return len(self._records)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self._read(r) for r in self._records[i]]
        return self._read(self._records[i])

    def __iter__(self):
        return (self._read(r) for r in self._records)


class File(Closing):
    """An open container. `records` lists every record (the index excluded)
    in file order; the typed properties read the records of one kind. Close
    it (or use `with`); arrays handed out stay valid after closing."""

    def __init__(self, path, *, scan=False, verify_checksums=True, max_record_bytes=0, max_records=0,
                 max_image_side=0, max_items=0):
        self.path = os.fspath(path)
        self._reader = C.c_void_p()
        self._map, self._address = None, 0
        self._init = make_init(max_record_bytes, max_records, max_image_side, max_items)
        self._max_bytes = max_record_bytes or DEFAULT_MAX_RECORD_BYTES
        try:
            fd = os.open(self.path, os.O_RDONLY)
            try:
                size = os.fstat(fd).st_size
                if size:
                    self._map = mmap.mmap(fd, 0, access=mmap.ACCESS_READ)
            finally:
                os.close(fd)
        except (OSError, ValueError) as e:
            raise ProbeseqError(IO, f"cannot open: {getattr(e, 'strerror', None) or e}", self.path) from None
        if self._map is not None:
            self._address = np.frombuffer(self._map, np.uint8, 1).ctypes.data
        flags = (OPEN_SCAN if scan else 0) | (0 if verify_checksums else OPEN_NO_VERIFY)
        rc = pseq.pseq_reader_open_memory(C.byref(self._reader), self._address or None, size, C.byref(self._init),
                                          flags)
        if rc:
            message = text(pseq.pseq_reader_message(self._reader))
            self.close()
            check(rc, message, self.path)
        major, minor = C.c_uint16(), C.c_uint16()
        pseq.pseq_reader_version(self._reader, C.byref(major), C.byref(minor))
        self.version = (major.value, minor.value)
        self.size = size
        info = S.RecordInfo()
        self.records = []
        for i in range(pseq.pseq_reader_count(self._reader)):
            self._check(pseq.pseq_reader_info(self._reader, i, C.byref(info)))
            self.records.append(Record.from_c(i, info))

    # ---- handle ----
    def close(self):
        """Close the reader. The mapping goes when the last array viewing it does."""
        if getattr(self, "_reader", None):
            pseq.pseq_reader_close(C.byref(self._reader))
        # Not mmap.close(): numpy views hold the mapping by reference only, so
        # it is unmapped when the last of them (or this file) lets go of it.
        self._map = None

    def __repr__(self):
        return f"<probeseq.File {self.path!r}: {len(self.records)} records>"

    def _check(self, rc, what=None):
        if rc:
            message = text(pseq.pseq_reader_message(self._reader)) if self._reader else ""
            check(rc, f"{what}: {message}" if what and message else (what or message or None), self.path)

    def _check_parse(self, rc, record):
        if rc:
            raise ProbeseqError(rc, f"record {record.index} ({record.kind} at offset {record.offset}): "
                                f"{text(pseq.pseq_strerror(rc))}", self.path)

    def _open_reader(self):
        if not self._reader:
            raise ProbeseqError(IO, "the file is closed", self.path)
        return self._reader

    # ---- records ----
    def by_kind(self, kind):
        """The records of one kind ("probe", or its number), in file order."""
        return [r for r in self.records if r.kind == kind or r.kind_code == kind]

    @property
    def kinds(self):
        """{kind name: number of records}."""
        counts = {}
        for r in self.records:
            counts[r.kind] = counts.get(r.kind, 0) + 1
        return counts

    def _load(self, record, parse):
        """parse(payload) on record's loaded and type-checked payload, which is
        released afterwards (so parse copies what it keeps, except mapped bytes)."""
        reader = self._open_reader()
        p = S.Payload()
        self._check(pseq.pseq_reader_load(reader, record.index, C.byref(p)))
        try:
            self._check_parse(pseq.pseq_parse_any(record.kind_code, C.byref(p), C.byref(self._init)), record)
            return parse(p)
        finally:
            pseq.pseq_payload_release(reader, C.byref(p))

    def _mapped(self, record, parse):
        """parse(payload) on record's payload used in place (pseq_reader_map):
        type-checked, but its checksum is not computed, which would read every
        page (verify() does)."""
        data, size = C.c_void_p(), C.c_size_t()
        self._check(pseq.pseq_reader_map(self._open_reader(), record.index, C.byref(data), C.byref(size)))
        p = S.Payload(data, size, None)
        self._check_parse(pseq.pseq_parse_any(record.kind_code, C.byref(p), C.byref(self._init)), record)
        return parse(p)

    def _typed(self, record, ctype, parser, convert):
        def parse(p):
            s = ctype()
            self._check_parse(parser(C.byref(p), C.byref(s)), record)
            return convert(s)
        return self._load(record, parse)

    def _kv(self, record):
        lst = S.KVList()
        reader = self._open_reader()
        self._check(pseq.pseq_read_kv(reader, record.index, C.byref(lst)), f"record {record.index} ({record.kind})")
        try:
            return {text(lst.items[i].key): text(lst.items[i].value) for i in range(lst.count)}
        finally:
            pseq.pseq_kv_list_free(reader, C.byref(lst))

    def read(self, record):
        """Record `record` (a Record or its index) as its typed object: a dict
        for session and provenance, Camera, Calibration, RawFrame,
        ExposureStack, a tracking array, Probe, Volume, Gap; bytes of the
        payload for kinds this library does not know."""
        if not isinstance(record, Record):
            record = self.records[record]
        k = record.kind_code
        if k in (SESSION, PROVENANCE):
            self._load(record, lambda p: None)  # type-checked like every other kind
            return self._kv(record)
        if k == CAMERA:
            return self._typed(record, S.Camera, pseq.pseq_parse_camera, Camera.from_c)
        if k == CALIBRATION:
            return self._typed(record, S.Calibration, pseq.pseq_parse_calibration, Calibration.from_c)
        if k == RAW_FRAME:
            frame = self._typed(record, S.RawFrame, pseq.pseq_parse_raw_frame, RawFrame.from_c)
            frame.exposures = self._exposures_at(frame.camera, frame.frame)
            return frame
        if k == EXPOSURE_STACK:
            return self._typed(record, S.ExposureStack, pseq.pseq_parse_exposure_stack, ExposureStack.from_c)
        if k == TRACKING:
            return self._typed(record, S.Tracking, pseq.pseq_parse_tracking, tracking_from_c)
        if k == TRACKING_UNCERTAINTY:
            return self._typed(record, S.TrackingUncertaintyList, pseq.pseq_parse_tracking_uncertainty,
                               tracking_uncertainty_from_c)
        if k == PROBE:
            return self._typed(record, S.Probe, pseq.pseq_parse_probe, self._probe)
        if k == VOLUME:
            ordinal = [r.index for r in self.by_kind(VOLUME)].index(record.index)
            if record.codec == 0:
                return self._mapped(record, lambda p: plain_volume(self, record, p, ordinal))
            return self._load(record, lambda p: plain_volume(self, record, p, ordinal))
        if k == PROBE_SET:
            ordinal = [r.index for r in self.by_kind(PROBE_SET)].index(record.index)
            parse = self._mapped if record.codec == 0 else self._load
            return parse(record, lambda p: plain_volume(self, record, p, ordinal, probe_set=True))
        if k == VOLUME_CODED:
            return self._load(record, lambda p: coded_volume(self, record, p, self._max_bytes))
        if k == GAP:
            return self._typed(record, S.Gap, pseq.pseq_parse_gap, Gap.from_c)
        return self._load(record, lambda p: C.string_at(p.data, p.size))

    def _probe(self, c):
        """A Probe; a sphere-view one with the sphere view of its camera's
        calibration in force (None when that calibration does not fit it,
        which pseq verify refuses)."""
        probe = Probe.from_c(c)
        view = S.SphereView()
        if c.mapping == MAP_SPHERE_VIEW and not pseq.pseq_probe_sphere_view(self._open_reader(), C.byref(c),
                                                                            C.byref(view)):
            probe.sphere = SphereView.from_c(view)
        return probe

    def _exposures_at(self, camera, frame):
        """The exposure table of the calibration in force at (camera, frame), or None."""
        i = C.c_size_t()
        if pseq.pseq_find_calibration(self._open_reader(), camera, frame, C.byref(i)):
            return None
        return self.read(i.value).exposures

    def _all(self, kind):
        return [self.read(r) for r in self.by_kind(kind)]

    # ---- by kind ----
    @property
    def session(self):
        """The session metadata: the session records' keys and values merged, in order."""
        merged = {}
        for d in self._all(SESSION):
            merged.update(d)
        return merged

    @property
    def sessions(self):
        return self._all(SESSION)

    @property
    def provenance(self):
        """One dict per provenance record (what produced or converted the file)."""
        return self._all(PROVENANCE)

    @property
    def cameras(self):
        return self._all(CAMERA)

    @property
    def calibrations(self):
        return self._all(CALIBRATION)

    @property
    def gaps(self):
        return self._all(GAP)

    @property
    def tracking(self):
        """Every tracking sample of the file, in record order, as a structured
        array: frame, time_us, position (3), orientation (w, x, y, z), quality."""
        blocks = self._all(TRACKING)
        return np.concatenate(blocks) if blocks else np.empty(0, S.TRACKING_DTYPE)

    @property
    def tracking_uncertainty(self):
        """Every tracking-uncertainty sample (pseq track's, spec/format.md
        section 6.13), in record order: frame, time_us, position_cov (6: m²,
        xx xy xz yy yz zz), rotation_cov (6: rad²), rms_rad, sightings, reserved."""
        blocks = self._all(TRACKING_UNCERTAINTY)
        return np.concatenate(blocks) if blocks else np.empty(0, S.TRACKING_UNCERTAINTY_DTYPE)

    @property
    def probes(self):
        """The probes, read one at a time when indexed or iterated."""
        return _Lazy(self.by_kind(PROBE), self.read)

    @property
    def raw_frames(self):
        return _Lazy(self.by_kind(RAW_FRAME), self.read)

    @property
    def exposure_stacks(self):
        return _Lazy(self.by_kind(EXPOSURE_STACK), self.read)

    @property
    def volumes(self):
        """Every probe volume, plain and wavelet-coded, in file order."""
        return _Lazy([r for r in self.records if r.kind_code in (VOLUME, VOLUME_CODED)], self.read)

    def volume(self, which=0):
        """The which-th probe volume (plain or coded; 0: the first)."""
        volumes = self.volumes
        if which >= len(volumes):
            raise ProbeseqError(NOT_FOUND, f"has no probe volume number {which} (counting from 0)" if which
                                else "has no probe volume (run pseq assemble)", self.path)
        return volumes[which]

    @property
    def probe_sets(self):
        """Every probe set (kind 13, for environment3D), in file order."""
        return _Lazy(self.by_kind(PROBE_SET), self.read)

    def probe_set(self, which=0):
        """The which-th probe set (0: the first)."""
        sets = self.probe_sets
        if which >= len(sets):
            raise ProbeseqError(NOT_FOUND, f"has no probe set number {which} (counting from 0)" if which
                                else "has no probe set (run pseq assemble --probe-set)", self.path)
        return sets[which]

    def verify(self):
        """Check every byte of the file (pseq_verify): a VerifyReport."""
        return verify(self.path, self._init)


class VerifyReport:
    """pseq_verify's findings: ok, code (of the first problem; 0 when clean),
    records, bad_records, unknown_kinds, has_index, and problems as a list of
    (offset, kind name or None, code, message)."""

    def __init__(self, code, report, problems):
        self.code, self.ok = code, code == 0
        self.records, self.bad_records = report.records, report.bad_records
        self.unknown_kinds, self.has_index = report.unknown_kinds, bool(report.has_index)
        self.problems = problems

    def __bool__(self):
        return self.ok

    def __repr__(self):
        return f"<probeseq.VerifyReport ok={self.ok} records={self.records} problems={len(self.problems)}>"


def verify(path, init=None):
    """Verify the container at `path` without opening it first (a file too
    damaged to open can still be verified): a VerifyReport."""
    problems = []

    def collect(user, problem):
        p = problem.contents
        problems.append((p.offset, text(pseq.pseq_kind_name(p.kind)) or None, p.code, text(p.message)))

    report = S.VerifyReport()
    callback = S.ProblemFn(collect)
    rc = pseq.pseq_verify(os.fsencode(path), C.byref(init) if init is not None else None, callback, None,
                          C.byref(report))
    return VerifyReport(rc, report, problems)


def open(path, **options):  # noqa: A001 (the package's entry point, as the issue names it)
    """Open the container at `path`: a File. Options: scan (walk the records
    when the index is missing), verify_checksums, and the reader's limits
    max_record_bytes, max_records, max_image_side, max_items (0: defaults).
    Raises ProbeseqError with the library's code and message."""
    return File(path, **options)


__all__ = ["File", "VerifyReport", "open", "verify"]
