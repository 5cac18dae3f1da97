#!/usr/bin/env bash
# A second opinion on an exported .glb: imports it into Blender in background mode and prints
# the frame range, the meshes (vertices, shape keys, armature) and one vertex position at one
# frame (scripts/blender_check.py). Skips with a message when Blender is absent (it is not part
# of CI; on Debian: apt-get install -y blender).
#     scripts/blender-check.sh FILE.glb [FRAME]
set -euo pipefail
if [ $# -lt 1 ]; then
    echo "usage: $0 FILE.glb [FRAME]" >&2
    exit 2
fi
if ! command -v blender >/dev/null 2>&1; then
    echo "skipping the Blender check: blender is not installed (apt-get install -y blender)"
    exit 0
fi
here="$(cd "$(dirname "$0")" && pwd)"
log="$(blender --background --factory-startup --python-exit-code 1 \
    --python "$here/blender_check.py" -- "$@" 2>&1)" || {
    echo "$log" | tail -20 >&2
    echo "the Blender check failed (Blender's glTF importer needs numpy: python3-numpy)" >&2
    exit 1
}
echo "$log" | sed -n '/^BLENDER_CHECK /,$p' | sed -e '1s/^BLENDER_CHECK //' -e '/^Blender quit/d'
