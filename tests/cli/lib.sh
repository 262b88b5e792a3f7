# lib.sh — helpers for CLI tests (sourced). Each test runs in its own
# temporary folder, reads only from $top_srcdir, and compares exit status,
# stdout and stderr with what is expected.
set -u
: "${PSEQ:?PSEQ must name the pseq binary (set by make check)}"
: "${top_srcdir:?}"
files="$top_srcdir/tests/files"
expected="$top_srcdir/tests/cli/expected"
work=$(mktemp -d "${TMPDIR:-/tmp}/pseq-cli-XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 99
failures=0

fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}

# run CMD...: runs it, leaving $status, out, err files
run() {
  "$@" >out 2>err
  status=$?
}

# expect STATUS CMD...: the exit status must be STATUS
expect() {
  want=$1; shift
  run "$@"
  [ "$status" -eq "$want" ] || { fail "'$*' exited $status, expected $want"; sed 's/^/  stderr: /' err >&2; }
}

# expect_stdout FILE: stdout of the last run equals the expected file
expect_stdout() {
  diff -u "$expected/$1" out >&2 || fail "stdout differs from $1"
}

# expect_stderr_line TEXT: stderr is exactly one line, equal to TEXT
expect_stderr_line() {
  [ "$(wc -l < err)" -eq 1 ] || fail "stderr is not one line: $(cat err)"
  [ "$(cat err)" = "$1" ] || fail "stderr is '$(cat err)', expected '$1'"
}

# grep_out PATTERN / grep_err PATTERN
grep_out() { grep -q -- "$1" out || fail "stdout lacks '$1': $(head -c 400 out)"; }
grep_err() { grep -q -- "$1" err || fail "stderr lacks '$1': $(cat err)"; }

# record_offset FILE KIND: the offset of FILE's first record of kind number
# KIND with a payload, found by walking the file here rather than with pseq
# (spec/format.md §3: records follow the 64-byte file header, each a 64-byte
# header with kind at byte 4 and stored_size at byte 32, then the payload
# padded to 64 bytes). Fails when there is none.
record_offset() {
  "${PYTHON3_SYSTEM:-python3}" - "$1" "$2" <<'PY'
import struct, sys
path, kind = sys.argv[1], int(sys.argv[2])
data = open(path, "rb").read()
at = 64
while at + 64 <= len(data) and data[at:at + 4] == b"PREC":
    k, = struct.unpack_from("<H", data, at + 4)
    size, = struct.unpack_from("<Q", data, at + 32)
    if k == kind and size > 0:
        print(at)
        sys.exit(0)
    at += 64 + (size + 63) // 64 * 64
sys.exit("no record of kind %d in %s" % (kind, path))
PY
}

finish() {
  [ "$failures" -eq 0 ] || { echo "$failures failure(s)" >&2; exit 1; }
  exit 0
}
