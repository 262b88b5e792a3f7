#!/bin/sh
# tests/layout/deps.sh — the folder rules of the layout (README "Layout"),
# checked on the include lines of every source file: an include names the
# folder it reaches into ("libformat/util/parallel.h", "capture/assemble.h"),
# public headers go by name ("pseq.h"), so the lines say what depends on what.
#   - libformat/ and its folders use nothing of capture/, render/, tools/;
#   - libpseq itself (libformat/*.c) uses only its own files, the public
#     headers and the header-only helpers of libformat/util/;
#   - capture/ and render/ do not include each other;
#   - tools/ include public or folder-level headers, never a private one
#     (*internal.h) of a library;
#   - libformat/include/pseq/ holds exactly the installed headers, and they
#     include only each other;
#   - no two headers anywhere share a name.
set -eu
cd "${top_srcdir:-.}"
failures=0
bad() {
    echo "deps: $*" >&2
    failures=$((failures + 1))
}

# "file:included-name" for every quoted include of a folder's sources.
includes() {
    find "$@" -type f \( -name '*.c' -o -name '*.h' -o -name '*.cc' \) -print | sort | while read -r f; do
        sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$f" | while read -r h; do
            echo "$f:$h"
        done
    done
}

checked=0
for line in $(includes libformat capture render tools); do
    checked=$((checked + 1))
    f=${line%%:*}
    h=${line#*:}
    case "$f:$h" in
    libformat/*:capture/* | libformat/*:render/* | libformat/*:tools/*)
        bad "$f includes $h: libformat depends on nothing of capture, render or tools" ;;
    capture/*:render/* | render/*:capture/*)
        bad "$f includes $h: capture and render do not include each other" ;;
    tools/*:*internal.h)
        bad "$f includes $h: a tool includes public or folder-level headers only" ;;
    esac
    case "$f" in
    libformat/include/pseq/*)
        [ -f "libformat/include/pseq/$h" ] || bad "$f includes $h: a public header includes public headers only" ;;
    libformat/*/*) ;;
    libformat/*)
        case "$h" in
        libformat/util/message.h | libformat/util/vecmath.h) ;;
        */*) bad "$f includes $h: libpseq uses only its own files and util's header-only helpers" ;;
        esac ;;
    esac
    # Every include resolves: beside the file, by folder from the top, or public.
    d=$(dirname "$f")
    [ -f "$d/$h" ] || [ -f "$h" ] || [ -f "libformat/include/pseq/$h" ] || [ "$h" = config.h ] ||
        bad "$f includes $h, which is none of: beside it, a path from the top, a public header"
done
[ "$checked" -gt 200 ] || bad "only $checked include lines found: is top_srcdir right?"

# The public folder holds exactly what libformat/local.mk installs.
installed=$(sed -n 's|^[[:space:]]*libformat/include/pseq/\([a-z_]*\.h\).*|\1|p' libformat/local.mk | sort)
present=$(cd libformat/include/pseq && ls *.h | sort)
[ "$installed" = "$present" ] || bad "libformat/include/pseq/ holds [$present] but libformat/local.mk installs [$installed]"

# One name, one header.
dups=$(find libformat capture render tools -name '*.h' -exec basename {} \; | sort | uniq -d)
[ -z "$dups" ] || bad "headers of the same name in two folders: $dups"

echo "deps: $checked include lines checked, $failures problems"
[ "$failures" -eq 0 ]
