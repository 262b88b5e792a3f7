"""List a container's records as 'kind camera frame payload-hash' lines,
walking the file by spec/format.md section 3 (not with our library), for
tests that compare files. Usage: records.py FILE [KIND ...]: only those
kinds (numbers); default all but provenance (9)."""
import struct
import sys

path, kinds = sys.argv[1], {int(k) for k in sys.argv[2:]}
data, off = open(path, "rb").read(), 64  # records start after the 64-byte file header
while off + 64 <= len(data) and data[off:off + 4] == b"PREC":
    kind, = struct.unpack_from("<H", data, off + 4)
    camera, frame = struct.unpack_from("<Iq", data, off + 12)
    stored, = struct.unpack_from("<Q", data, off + 32)
    digest, = struct.unpack_from("<Q", data, off + 48)
    if kind == 255:  # the index: no more records
        break
    if (kind in kinds) if kinds else kind != 9:
        print(kind, camera, frame, "%016x" % digest)
    off += 64 + (stored + 63) // 64 * 64
