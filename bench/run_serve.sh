#!/usr/bin/env bash
# Latency of gridlight serve in a real browser (Debian's chromium driven by
# playwright-core), on the blunt fin anchor scene at 512x512 over loopback:
# transfer-function edits, view-drag previews and the full frame after a
# drag, each timed in the page from request to decoded image, with the
# server's render and PNG-encode times; plus the PNG encoder alone.
# Writes bench/results/serve-<host>[-LABEL].md (and .json beside it).
#   bench/run_serve.sh [BUILD_DIR] [N] [LABEL]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
n="${2:-15}"
label="${3:+-$3}"
shared="$here/../shared"
gl="$build/gridlight"
[ -x "$gl" ] && [ -x "$build/bench/bench_png" ] || { echo "build first: cmake --build $build" >&2; exit 1; }
[ -f "$here/tests/browser/node_modules/playwright-core/package.json" ] || { echo "run tools/install_deps.sh first (playwright-core)" >&2; exit 1; }
mkdir -p "$here/bench/results"
host="$(hostname -s 2>/dev/null || echo machine)"
out="$here/bench/results/serve-$host$label.md"
json="$here/bench/results/serve-$host$label.json"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
scene="$shared/scenes/bluntfin_anchor.json"
node "$here/tests/browser/serve_test.mjs" --gridlight "$gl" --out "$work" --scene "$scene" --data-root "$shared" \
  --bench "$n" > "$work/log.txt"
png="$("$build/bench/bench_png" "$scene")"
python3 - "$work/bench.json" "$png" "$n" > "$json" <<'PY'
import json, sys
page = json.load(open(sys.argv[1]))
print(json.dumps({"page": page, "png": json.loads(sys.argv[2]), "n": int(sys.argv[3])}, indent=2))
PY
cpu="$(lscpu | sed -n 's/^Model name:[ ]*//p' | head -1)"
{
  echo "# gridlight serve: latency in the browser"
  echo
  echo "- date: $(date -u +%Y-%m-%dT%H:%MZ), commit $(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)"
  echo "- machine: $cpu, $(nproc) cores, $(free -g | awk '/^Mem:/ {print $2}') GiB; server, chromium and node on the same machine"
  echo "- device: $("$gl" devices | head -2 | tr '\n' ' ' | sed 's/  */ /g')"
  echo "- browser: $(/usr/bin/chromium --version 2>/dev/null | head -1) (headless), node $(node --version)"
  echo "- method: \`bench/run_serve.sh\`: blunt fin anchor at 512x512, $n transfer-function edits (an opacity point moved), $n drags of three steps (a preview each) and the full frame after each drag; medians; total is from the page's request to the decoded image, render and encode are the server's, decode is createImageBitmap, transfer is what is left (socket, queueing, the browser's event loop)"
  echo
  python3 - "$json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
p, png = r["page"], r["png"]
print("| step | target | total ms | render ms | encode ms | transfer ms | decode ms | PNG kB | modes |")
print("|---|---|---|---|---|---|---|---|---|")
for key, name, target in [("tf_edit", "transfer-function edit", "<= 100"), ("view_preview", "view drag: preview (256x256)", "<= 100"), ("view_full", "view: full image after the drag", "<= 250")]:
    s = p[key]
    f = lambda v: "n/a" if v is None else f"{v:.1f}"
    print(f"| {name} | {target} | {f(s['total_ms'])} | {f(s['render_ms'])} | {f(s['encode_ms'])} | {f(s['transfer_ms'])} | {f(s['decode_ms'])} | {s['png_bytes']/1024:.1f} | {', '.join(s['modes'])} |")
print()
print(f"PNG encoder alone (`bench_png`, {png['image']}, median of 21): {png['encode_ms_median']:.2f} ms (target <= 10), "
      f"{png['png_bytes']} bytes of {png['raw_bytes']} raw: {png['ratio']:.1f}:1, {png['saved_percent']:.0f} % saved.")
PY
} > "$out"
cat "$out"
