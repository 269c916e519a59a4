#!/usr/bin/env bash
# Frame benchmark of the anchor scenes at 256x256 and 512x512, under the
# averaged model (the seed's, which the anchor scenes name) and the
# preintegrated model (the default): median of N frames after a warm-up, per
# phase, with peak memory, the machine and the device; then the render
# kernel's speedup from 1 to 2 PoCL threads (POCL_MAX_PTHREAD_COUNT) on
# bluntfin_anchor at 512x512. Writes bench/results/frames-<host>[-LABEL].md (and .json beside it).
#   bench/run_frames.sh [BUILD_DIR] [REPEAT] [LABEL]
# LABEL names another build's results, e.g. a baseline commit's, so that both
# sides of a comparison can be run in one session on one machine.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
repeat="${2:-7}"
label="${3:+-$3}"
shared="$here/../shared/scenes"
gl="$build/gridlight"
[ -x "$gl" ] || { echo "build first: cmake --build $build --target gridlight" >&2; exit 1; }
mkdir -p "$here/bench/results"
host="$(hostname -s 2>/dev/null || echo machine)"
out="$here/bench/results/frames-$host$label.md"
json="$here/bench/results/frames-$host$label.json"
cpu="$(lscpu | sed -n 's/^Model name:[ ]*//p' | head -1)"
cores="$(nproc)"
mem="$(free -g | awk '/^Mem:/ {print $2}') GiB"
device="$("$gl" devices | head -2 | tr '\n' ' ' | sed 's/  */ /g')"
commit="${COMMIT:-$(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)}"  # COMMIT=: the build's own, when it is another commit's
{
  echo "# Frame benchmark"
  echo
  echo "- date: $(date -u +%Y-%m-%dT%H:%MZ), commit $commit"
  echo "- machine: $cpu, $cores cores, $mem"
  echo "- device: $device"
  echo "- method: \`gridlight bench SCENE --repeat $repeat\`: grid set up once, one warm-up frame, then the median of $repeat frames; TF-only: median of $repeat two-phase re-composites from kept lists; peak memory is the process's VmHWM after the frames (before two-phase lists are kept); view change: median of $repeat frames each after turning the camera 5 degrees about its view-up axis on the live renderer, and its ratio to a repeated frame of the same view measured beside it (builds before the Renderer API have no such bench: n/a)"
  echo
  echo "| scene | model | image | transform ms | view sort ms | task order ms | render ms | frame ms | view change ms | view change / frame | TF-only ms | peak MiB | faces in image | refs | depth complexity |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
} > "$out"
echo "[" > "$json"
first=1
models="${MODELS:-averaged preintegrated}"  # MODELS=averaged: a build that knows no other
for scene in bluntfin_anchor post_anchor; do
  for size in 256 512; do
  for model in $models; do  # side by side: the machine drifts between runs
    r="$("$gl" bench "$shared/$scene.json" --repeat "$repeat" --set image.width=$size --set image.height=$size --set render.optical_model=$model)"
    [ $first -eq 1 ] || echo "," >> "$json"
    first=0
    echo "$r" >> "$json"
    python3 - "$scene" "$size" "$r" "$model" >> "$out" <<'PY'
import json, sys
scene, size, r, model = sys.argv[1], sys.argv[2], json.loads(sys.argv[3]), sys.argv[4]
m = r["median_ms"]
vc = f"{m['view_change']:.1f}" if "view_change" in m else "n/a"
ratio = f"{r['view_change_per_frame']:.2f}" if "view_change_per_frame" in r else "n/a"
print(f"| {scene} | {model} | {size}x{size} | {m['transform']:.2f} | {m['view_sort']:.2f} | {m['task_order']:.2f} | "
      f"{m['render']:.1f} | {m['frame']:.1f} | {vc} | {ratio} | {m.get('tf_only', float('nan')):.1f} | {r['peak_rss_mib']:.0f} | {r['faces_in_image']} | "
      f"{r['face_references']} | {r['depth_complexity']:.1f} |")
PY
  done
  done
done
echo "]" >> "$json"
{
  echo
  echo "Render kernel on 1 and 2 PoCL threads (POCL_MAX_PTHREAD_COUNT), bluntfin_anchor 512x512, medians of $repeat frames, the two runs alternated twice:"
  echo
  echo "| model | threads | render ms | TF-only ms | frame ms |"
  echo "|---|---|---|---|---|"
} >> "$out"
for model in $models; do
  for round in 1 2; do
    for t in 1 2; do
      r="$(POCL_MAX_PTHREAD_COUNT=$t "$gl" bench "$shared/bluntfin_anchor.json" --repeat "$repeat" --set render.optical_model=$model)"
      python3 - "$model" "$t" "$r" >> "$out" <<'PY'
import json, sys
model, t, r = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
m = r["median_ms"]
print(f"| {model} | {t} | {m['render']:.1f} | {m.get('tf_only', float('nan')):.1f} | {m['frame']:.1f} |")
PY
    done
  done
done
cat "$out"
