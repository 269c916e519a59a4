#!/usr/bin/env bash
# Scaling benchmark (issue 12): synthetic thick shells of n^3 nodes
# (bench_make_shell: 270 degrees of a spherical shell, one block, raw
# float32 Plot3D), rendered at 512x512 beside the blunt fin anchor scene.
# Per grid: read throughput from the page cache (bench_read), the first frame
# (`gridlight render --stats-json`: grid set-up, tiles re-rendered, peak
# memory) and the median of REPEAT warm frames (`gridlight bench`: each
# phase), then ns per intersection, set-up ns per face, view sort ns per face
# in the image, bytes per face and per node; the 192^3 shell also at 1024^2
# and 2048^2 (depth against crossings per face reference). Writes
# bench/results/scaling-<host>.md, .json and a log-log plot of each phase's
# time against cells, .svg.
#   bench/run_scaling.sh [BUILD_DIR] [N ...]     (default N: 32 64 128 192 256 464)
# REPEAT (default 3) warm frames; WORK (default ${TMPDIR:-/tmp}/gridlight-scaling)
# holds the generated grids, which are not kept in the repository. N=464 is
# the 10^8-cell grid of issue 12 (1.6 GB of files, about 10 GiB of memory:
# it renders in batches; about 5 minutes of the run's 15 on a 2-core VM).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
shift || true
sizes="${*:-32 64 128 192 256 464}"
repeat="${REPEAT:-3}"
work="${WORK:-${TMPDIR:-/tmp}/gridlight-scaling}"
gl="$build/gridlight"
make_shell="$build/bench/bench_make_shell"
read_bench="$build/bench/bench_read"
for b in "$gl" "$make_shell" "$read_bench"; do
  [ -x "$b" ] || { echo "run_scaling: build first: cmake --build $build (missing $b)" >&2; exit 1; }
done
mkdir -p "$work" "$here/bench/results"
host="$(hostname -s 2>/dev/null || echo machine)"
out="$here/bench/results/scaling-$host"
fmt="raw,little,multi,float32,no-iblank,function"
rows="$work/rows.jsonl"
: > "$rows"

# One grid: NAME SCENE [GRID SOLUTION FORMAT]
measure() {
  local name="$1" scene="$2" grid="${3:-}" sol="${4:-}" format="${5:-}"
  local readj='{}'
  if [ -n "$grid" ]; then readj="$("$read_bench" "$grid" "$sol" 3 "$format")"; fi
  local first="$work/$name.stats.json" timef="$work/$name.time"
  if ! /usr/bin/time -f "%M" -o "$timef" "$gl" render "$scene" -o "$work/$name.png" --stats-json "$first" \
      > "$work/$name.log" 2>&1; then
    echo "run_scaling: $name: the first frame failed: $(tail -1 "$work/$name.log")" >&2
    python3 -c 'import json,sys; print(json.dumps({"name": sys.argv[1], "error": sys.argv[2]}))' "$name" \
      "$(tail -1 "$work/$name.log")" >> "$rows"
    return 0
  fi
  local warm
  warm="$("$gl" bench "$scene" --repeat "$repeat" 2>/dev/null)"
  python3 - "$name" "$first" "$(tail -1 "$timef")" "$warm" "$readj" >> "$rows" <<'PY'
import json, sys
name, first_path, peak_kib, warm, readj = sys.argv[1], sys.argv[2], float(sys.argv[3]), json.loads(sys.argv[4]), json.loads(sys.argv[5])
s = json.load(open(first_path))
t = s["time_ms"]
m = warm["median_ms"]
faces = s["faces"]["total"]
inimg = s["faces"]["in_image"]
row = {
    "name": name, "faces": faces, "faces_in_image": inimg, "references": s["face_references"],
    "depth_complexity": s["depth_complexity"], "intersections": s["intersections"],
    "tiles_rerendered": s["tiles_rerendered"], "list_capacity": s["list_capacity"],
    "first_frame_ms": t["total"], "grid_setup_ms": t["grid_setup"], "prepare_ms": t["prepare"],
    "transform_ms": m["transform"], "view_sort_ms": m["view_sort"], "view_sort_count_ms": m.get("view_sort_count"),
    "view_sort_allocate_ms": m.get("view_sort_allocate"), "view_sort_fill_ms": m.get("view_sort_fill"),
    "render_ms": m["render"], "frame_ms": m["frame"], "view_change_ms": m["view_change"],
    "peak_first_mib": peak_kib / 1024.0, "peak_warm_mib": warm["peak_rss_mib"],
    "read_gb_per_s": readj.get("gb_per_s"), "read_bytes": readj.get("bytes"),
    "batches": s.get("batches", 0), "batch_setup_ms": m.get("batch_setup"), "merge_ms": m.get("merge"),
    "view_change_rerendered_max": warm.get("tiles_rerendered_max", {}).get("view_change"),
}
row["ns_per_intersection"] = 1e6 * m["render"] / max(1, s["intersections"])
row["setup_ns_per_face"] = 1e6 * t["grid_setup"] / max(1, faces)
row["view_sort_ns_per_face_in_image"] = 1e6 * m["view_sort"] / max(1, inimg)
row["bytes_per_face"] = peak_kib * 1024.0 / max(1, faces)
print(json.dumps(row))
PY
  echo "run_scaling: $name done" >&2
}

measure bluntfin_anchor "$here/../shared/scenes/bluntfin_anchor.json"
for n in $sizes; do
  [ -f "$work/shell$n.xyz" ] || "$make_shell" "$n" "$work"
  measure "shell$n" "$work/shell$n.json" "$work/shell$n.xyz" "$work/shell$n.f" "$fmt"
done

# The 192^3 shell at 512^2, 1024^2 and 2048^2 beside the blunt fin (when 192
# is among the sizes): the same depth complexity with more crossings per face
# reference, to tell a cost per crossing that grows with depth from a cost
# per reference (at 512x512 a 192^3 face is smaller than a pixel). Render
# time: the faster of two `gridlight render --stats-json` runs of each.
res_rows="$work/rows_resolution.jsonl"
: > "$res_rows"
if [[ " $sizes " == *" 192 "* ]]; then
  res_names=(bluntfin_anchor shell192 shell192 shell192)
  res_scenes=("$here/../shared/scenes/bluntfin_anchor.json" "$work/shell192.json" "$work/shell192.json" "$work/shell192.json")
  res_px=(512 512 1024 2048)
  for i in "${!res_names[@]}"; do
    name="${res_names[$i]}" scene="${res_scenes[$i]}" px="${res_px[$i]}"
    rm -f "$work/${name}_${px}_1.stats.json" "$work/${name}_${px}_2.stats.json"  # no stale figures if a run fails
    for k in 1 2; do
      "$gl" render "$scene" -o "$work/${name}_$px.png" --set image.width=$px --set image.height=$px \
        --stats-json "$work/${name}_${px}_$k.stats.json" > "$work/${name}_$px.log" 2>&1 ||
        echo "run_scaling: $name at ${px}x$px failed: $(tail -1 "$work/${name}_$px.log")" >&2
    done
    python3 - "$name" "$px" "$work/${name}_${px}_1.stats.json" "$work/${name}_${px}_2.stats.json" >> "$res_rows" <<'PY' || true
import json, sys
name, px = sys.argv[1], int(sys.argv[2])
runs = [json.load(open(p)) for p in sys.argv[3:]]
s = runs[-1]
render = min(r["time_ms"]["render"] for r in runs)
print(json.dumps({"name": name, "image": px, "depth_complexity": s["depth_complexity"],
                  "intersections": s["intersections"], "references": s["face_references"],
                  "render_ms": render, "ns_per_intersection": 1e6 * render / max(1, s["intersections"]),
                  "tiles_rerendered": s["tiles_rerendered"]}))
PY
  done
  echo "run_scaling: shell192 at 512, 1024 and 2048 done" >&2
fi

cpu="$(lscpu | sed -n 's/^Model name:[ ]*//p' | head -1)"
device="$("$gl" devices | head -2 | tr '\n' ' ' | sed 's/  */ /g')"
commit="$(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)"
python3 - "$rows" "$out" "$cpu, $(nproc) cores, $(free -g | awk '/^Mem:/ {print $2}') GiB" "$device" "$commit" "$repeat" "$res_rows" <<'PY'
import json, math, sys, datetime
rows_path, out, machine, device, commit, repeat, res_path = sys.argv[1:8]
rows = [json.loads(l) for l in open(rows_path) if l.strip()]
res_rows = [json.loads(l) for l in open(res_path) if l.strip()]
json.dump({"machine": machine, "device": device, "commit": commit, "rows": rows, "resolution_rows": res_rows},
          open(out + ".json", "w"), indent=1)
f = lambda v, d=1: "n/a" if v is None else f"{v:.{d}f}"
# Peak memory per face beyond the process's fixed part (the OpenCL runtime,
# kernels), taken as the blunt fin's: what a larger grid adds per face.
def marginal(r):
    if base is None or r is base or r["faces"] <= base["faces"]:
        return "n/a"
    return f"{(r['peak_first_mib'] - base['peak_first_mib']) * 1048576.0 / (r['faces'] - base['faces']):.0f}"
with open(out + ".md", "w") as md:
    md.write("# Scaling benchmark\n\n")
    md.write(f"- date: {datetime.datetime.utcnow():%Y-%m-%dT%H:%MZ}, commit {commit}\n- machine: {machine}\n- device: {device}\n")
    md.write(f"- method: `bash bench/run_scaling.sh`: shells from `bench_make_shell N` at 512x512, averaged model, 1 spp; "
             f"first frame from `gridlight render --stats-json` (grid set-up, tiles re-rendered, peak RSS by /usr/bin/time); "
             f"warm phases: medians of {repeat} `gridlight bench` frames; read: `bench_read` (page cache, median of 3)\n\n")
    md.write("| grid | faces | faces in image | refs | depth complexity | intersections | render ms | ns per intersection | tiles re-rendered | grid set-up ms | set-up ns/face | view sort ms (count/alloc/fill) | view sort ns/face in image | frame ms | view change ms | first frame ms | peak MiB | bytes/face | bytes/face beyond the blunt fin's | read GB/s |\n")
    md.write("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    base = next((r for r in rows if r["name"] == "bluntfin_anchor" and "error" not in r), None)
    for r in rows:
        if "error" in r:
            md.write(f"| {r['name']} | failed: {r['error']} |" + " |" * 18 + "\n")
            continue
        md.write(f"| {r['name']} | {r['faces']} | {r['faces_in_image']} | {r['references']} | {r['depth_complexity']:.0f} | {r['intersections']} | "
                 f"{r['render_ms']:.0f} | {r['ns_per_intersection']:.0f} | {r['tiles_rerendered']} | {r['grid_setup_ms']:.0f} | {r['setup_ns_per_face']:.0f} | "
                 f"{r['view_sort_ms']:.0f} ({f(r['view_sort_count_ms'],0)}/{f(r['view_sort_allocate_ms'],0)}/{f(r['view_sort_fill_ms'],0)}) | {r['view_sort_ns_per_face_in_image']:.0f} | "
                 f"{r['frame_ms']:.0f} | {r['view_change_ms']:.0f} | {r['first_frame_ms']:.0f} | {r['peak_first_mib']:.0f} | {r['bytes_per_face']:.0f} | {marginal(r)} | {f(r['read_gb_per_s'], 2)} |\n")
    batched = [r for r in rows if "error" not in r and r.get("batches", 0) > 1]
    if batched:
        md.write("\nGrids rendered in batches (warm frames, medians): each frame sets the batches up again and merges their lists.\n\n")
        md.write("| grid | batches | batch set-up ms | merge and composite ms | view change ms | most tiles re-rendered in a view change |\n|---|---|---|---|---|---|\n")
        for r in batched:
            md.write(f"| {r['name']} | {r['batches']} | {f(r['batch_setup_ms'],0)} | {f(r['merge_ms'],0)} | {r['view_change_ms']:.0f} | {r['view_change_rerendered_max']} |\n")
    if res_rows:
        md.write("\nDepth complexity against crossings per face reference: the 192³ shell at 512², 1024² and 2048² beside the blunt fin "
                 "(render: the faster of two `gridlight render` runs each, one after another).\n\n")
        md.write("| grid | image | depth complexity | crossings per reference | render ms | ns per intersection | ratio to the blunt fin's | tiles re-rendered |\n|---|---|---|---|---|---|---|---|\n")
        rbase = next((r for r in res_rows if r["name"] == "bluntfin_anchor"), None)
        for r in res_rows:
            ratio = "n/a" if rbase is None else f"{r['ns_per_intersection'] / rbase['ns_per_intersection']:.2f}"
            md.write(f"| {r['name']} | {r['image']}x{r['image']} | {r['depth_complexity']:.0f} | {r['intersections'] / max(1, r['references']):.2f} | "
                     f"{r['render_ms']:.0f} | {r['ns_per_intersection']:.1f} | {ratio} | {r['tiles_rerendered']} |\n")
    md.write(f"\nPlot: [scaling-{out.split('scaling-')[-1]}.svg](scaling-{out.split('scaling-')[-1]}.svg) (time per phase against faces, log-log).\n")

# Log-log plot of each phase against faces, hand-written SVG (no plotting library needed).
pts = [r for r in rows if "error" not in r and r["name"].startswith("shell")]
series = [("grid set-up (first frame)", "grid_setup_ms", "#1f77b4"), ("view sort", "view_sort_ms", "#ff7f0e"),
          ("render (tiles)", "render_ms", "#2ca02c"), ("frame", "frame_ms", "#d62728")]
W, H, L, B, R, T = 640, 420, 70, 50, 180, 20
if len(pts) >= 2:
    xs = [math.log10(p["faces"]) for p in pts]
    ys = [math.log10(max(p[k], 1e-3)) for p in pts for _, k, _ in series]
    x0, x1 = math.floor(min(xs)), math.ceil(max(xs))
    y0, y1 = math.floor(min(ys)), math.ceil(max(ys))
    X = lambda v: L + (v - x0) / (x1 - x0) * (W - L - R)
    Y = lambda v: H - B - (v - y0) / (y1 - y0) * (H - B - T)
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>']
    for e in range(x0, x1 + 1):
        svg.append(f'<line x1="{X(e):.1f}" y1="{T}" x2="{X(e):.1f}" y2="{H-B}" stroke="#ddd"/><text x="{X(e):.1f}" y="{H-B+16}" text-anchor="middle">1e{e}</text>')
    for e in range(y0, y1 + 1):
        svg.append(f'<line x1="{L}" y1="{Y(e):.1f}" x2="{W-R}" y2="{Y(e):.1f}" stroke="#ddd"/><text x="{L-6}" y="{Y(e)+4:.1f}" text-anchor="end">1e{e} ms</text>')
    svg.append(f'<text x="{(L+W-R)/2:.0f}" y="{H-10}" text-anchor="middle">faces (log)</text>')
    for i, (label, key, colour) in enumerate(series):
        d = " ".join(f"{X(math.log10(p['faces'])):.1f},{Y(math.log10(max(p[key], 1e-3))):.1f}" for p in pts)
        svg.append(f'<polyline points="{d}" fill="none" stroke="{colour}" stroke-width="2"/>')
        for p in pts:
            svg.append(f'<circle cx="{X(math.log10(p["faces"])):.1f}" cy="{Y(math.log10(max(p[key], 1e-3))):.1f}" r="3" fill="{colour}"/>')
        svg.append(f'<rect x="{W-R+10}" y="{T+20*i}" width="12" height="12" fill="{colour}"/><text x="{W-R+28}" y="{T+20*i+11}">{label}</text>')
    svg.append("</svg>")
    open(out + ".svg", "w").write("\n".join(svg))
print(open(out + ".md").read())
PY
