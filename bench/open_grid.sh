# Sourced by the routing benchmarks: open_grid W H writes an open W x H movingai
# map into $tmp and prints its path.
open_grid() {
  local w=$1 h=$2 f="$tmp/open-$1x$2.map"
  { echo "type octile"; echo "height $h"; echo "width $w"; echo "map"
    for ((y = 0; y < h; y++)); do printf '%*s\n' "$w" '' | tr ' ' '.'; done; } > "$f"
  echo "$f"
}
