#!/bin/sh
# bagit.sh — pseq archive export --bagit: a BagIt bag that another site
# checks with coreutils' `sha256sum -c` from inside the bag (there is no
# BagIt tool in Debian), with the session keys in bag-info.txt; a file
# damaged in the archive is not exported; an existing OUT is refused.
. "$top_srcdir/tests/cli/lib.sh"
. "$top_srcdir/tests/archive/lib.sh"
make_sessions lineage
make_probes 2 p2.pseq
"$PSEQ" archive init A > /dev/null || exit 99
"$PSEQ" archive add A sim.pseq conv.pseq p2.pseq > /dev/null || exit 99
sim=$(id_of sim.pseq) conv=$(id_of conv.pseq)

expect 0 "$PSEQ" archive export A "$sim" "$conv" --bagit bag
[ -d bag ] && [ ! -e bag.partial-* ] 2>/dev/null || fail "no bag, or its temporary left behind"
(cd bag && sha256sum -c --strict manifest-sha256.txt) > check 2>&1 || fail "sha256sum -c of the manifest: $(cat check)"
(cd bag && sha256sum -c --strict tagmanifest-sha256.txt) > check 2>&1 || fail "sha256sum -c of the tag manifest"
[ "$(wc -l < bag/manifest-sha256.txt)" -eq 2 ] || fail "the manifest does not list 2 files"
cmp -s sim.pseq "bag/data/sim-$sim.pseq" || fail "the bag's copy differs"
grep -qx "BagIt-Version: 1.0" bag/bagit.txt || fail "bagit.txt"
bytes=$(($(stat -c %s sim.pseq) + $(stat -c %s conv.pseq)))
grep -qx "Payload-Oxum: $bytes.2" bag/bag-info.txt || fail "Payload-Oxum is not $bytes.2: $(cat bag/bag-info.txt | head -3)"
grep -qx "Pseq-Session: $sim name=fig9-stripes" bag/bag-info.txt || fail "bag-info lacks the session keys"
# The check can fail: one flipped byte in the bag is found.
"$PY" -c 'import sys; f=open(sys.argv[1],"r+b"); f.seek(200); b=f.read(1); f.seek(200); f.write(bytes([b[0]^1]))' "bag/data/sim-$sim.pseq"
(cd bag && sha256sum -c --strict --quiet manifest-sha256.txt) > /dev/null 2>&1 && fail "sha256sum -c missed a flipped byte"

expect 1 "$PSEQ" archive export A "$sim" --bagit bag
[ "$(wc -l < err)" -eq 1 ] || fail "an existing OUT: $(cat err)"
# A file that changed in the archive is not handed on.
victim="A/files/undated/conv-$conv.pseq"
chmod u+w "$victim"
"$PY" -c 'import sys; f=open(sys.argv[1],"r+b"); f.seek(300); b=f.read(1); f.seek(300); f.write(bytes([b[0]^1]))' "$victim"
expect 1 "$PSEQ" archive export A "$sim" "$conv" --bagit bag2
grep_err "is not the catalogued $(sha conv.pseq)"
[ -e bag2 ] && fail "a failed export left its bag"
ls | grep -q 'bag2.partial' && fail "a failed export left its temporary bag"
finish
