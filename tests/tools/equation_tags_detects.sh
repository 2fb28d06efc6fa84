#!/usr/bin/env bash
# tools.equation_tags can fail: docs/equations.md against a tree that holds no code must be
# refused, naming the rows without a tag.
#   equation_tags_detects.sh PYTHON CHECKER SOURCE_DIR
set -u
python=$1 checker=$2 source=$3
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
mkdir -p "$d/docs" "$d/host"
cp "$source/docs/equations.md" "$d/docs/"
out=$("$python" "$checker" "$d")
rc=$?
echo "$out"
[ $rc -ne 0 ] && grep -q "seed 000 eq. (5) has no '// Implements' tag" <<< "$out"
