#!/bin/sh
# options.sh — every command parses its options with getopt_long
# (tools/cli_options.c): "--name=value", unambiguous abbreviations, grouped
# short flags, "-ovalue", "--" ending the options, and values that start
# with '-'; arguments stay in the order given (whatever POSIXLY_CORRECT
# says), and the errors are our one-line messages naming the option.
. "$top_srcdir/tests/cli/lib.sh"
cp "$files/good-every-kind.pseq" every.pseq

# --name=value and abbreviations; messages name the option in full
expect 0 "$PSEQ" info --js every.pseq; grep_out '"records": 23'
expect 0 "$PSEQ" verify --qu every.pseq; [ -s out ] && fail "verify --qu printed: $(cat out)"
expect 0 "$PSEQ" info --he; grep_out "usage: pseq info"
expect 2 "$PSEQ" info every.pseq --json=1; grep_err "^pseq info: --json takes no value$"
expect 2 "$PSEQ" capture simulate --supers 0 x.pseq
grep_err "^pseq capture simulate: --supersample: '0' is not a whole number from 1 to 16$"
expect 2 "$PSEQ" fig9 --size=0x4; grep_err "^pseq fig9: --size: '0x4' is not a size WxH"
expect 2 "$PSEQ" export exr every.pseq --f
grep_err "^pseq export exr: option '--f' is ambiguous (--force, --frames, --float)$"

# a missing value, by the name it was given
expect 2 "$PSEQ" export exr every.pseq -o; grep_err "^pseq export exr: -o needs a value$"
expect 2 "$PSEQ" export exr every.pseq --out; grep_err "^pseq export exr: --output needs a value$"
grep -q "try 'pseq export exr --help'" err || fail "no hint to --help: $(cat err)"

# unknown options, named as given
expect 2 "$PSEQ" render --bogus=3 scene.json; grep_err "^pseq render: unknown option '--bogus=3'$"
expect 2 "$PSEQ" verify -qx every.pseq; grep_err "^pseq verify: unknown option '-qx'$"

# a value is the next argument whatever it starts with; grouped flags and -oVALUE
expect 2 "$PSEQ" import --start-time -5; grep_err "OUT and PATTERN are needed"
expect 2 "$PSEQ" import --start-time=-5; grep_err "OUT and PATTERN are needed"
expect 2 "$PSEQ" convert -qf; grep_err "convert needs IN and OUT"
expect 2 "$PSEQ" export vdb every.pseq -ox.vdb --directions 4x4; grep_err "are for --lighting"

# "--" ends the options: a file named like one is then an argument
cp every.pseq ./-x.pseq
expect 0 "$PSEQ" verify -- -x.pseq; grep_out "^-x.pseq: ok"
expect 2 "$PSEQ" verify -x.pseq; grep_err "unknown option '-x.pseq'"
expect 1 "$PSEQ" info -- --json; grep_err "^pseq info: --json: No such file or directory$"

# arguments in the order given: the second FILE is refused before a later
# option is looked at, and POSIXLY_CORRECT does not stop options after FILE
expect 2 "$PSEQ" info every.pseq every.pseq --bogus; grep_err "one FILE only"
expect 2 "$PSEQ" info --bogus every.pseq every.pseq; grep_err "unknown option '--bogus'"
expect 0 env POSIXLY_CORRECT=1 "$PSEQ" info every.pseq --json; grep_out '"records": 23'

finish
