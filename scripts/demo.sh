#!/usr/bin/env bash
# Installs, builds and runs the default scene on 2 MPI ranks; prints where the output is.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
source "$root/scripts/env.sh"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh" release
scene=${1:-$root/configs/scenes/default.yaml}
cd "$root"
mpirun -n 2 "$root/build/apps/caldera" run "$scene" --overwrite  # a demo replaces its last output
out=$(awk '/directory:/ {gsub(/[{},]/, " "); for (i = 1; i <= NF; i++) if ($i == "directory:") print $(i+1)}' "$scene" | head -n 1)
last=$(ls "$root/$out"/frame_*.h5 | tail -n 1)
/usr/bin/python3 "$root/scripts/render_frame.py" "$last" -o "$root/$out/last_frame.png"
cat <<TEXT

Output: $root/$out
  ParaView:  paraview $root/$out/particles.xdmf
  Picture:   $root/$out/last_frame.png  (scripts/render_frame.py renders any frame)
TEXT
