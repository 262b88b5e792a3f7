"""tests/python/golden.sh: FILES/expected.txt's codes from the package."""
import os
import sys

import probeseq
from probeseq import errors

files = sys.argv[1]
failures = checked = 0


def read_all(path):
    """0, or the code of the first ProbeseqError reading every record."""
    try:
        with probeseq.open(path) as f:
            for r in f.records:
                f.read(r)
    except probeseq.ProbeseqError as e:
        if str(path) not in str(e) or not e.message:
            print(f"FAIL {path}: message does not name the file: {e}")
            return -1
        return e.code
    return 0


with open(os.path.join(files, "expected.txt")) as listing:
    for line in listing:
        fields = line.split()
        if line.startswith("#") or len(fields) != 3:
            continue
        name, want_read, want_verify = fields[0], int(fields[1]), int(fields[2])
        path = os.path.join(files, name)
        got_read, got_verify = read_all(path), probeseq.verify(path).code
        if (got_read, got_verify) != (want_read, want_verify):
            print(f"FAIL {name}: read {got_read} (want {want_read}), verify {got_verify} (want {want_verify})")
            failures += 1
        checked += 1

for path, code in (("/nonexistent/x.pseq", errors.IO), (files, errors.IO)):
    got = read_all(path)
    if got != code:
        print(f"FAIL {path}: code {got}, want {code}")
        failures += 1
print(f"golden files checked: {checked}")
sys.exit(1 if failures or checked < 15 else 0)
