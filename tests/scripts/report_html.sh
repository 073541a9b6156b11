#!/usr/bin/env bash
# `exorehab report` on a walk, a map and a campaign directory: each page renders in Debian's
# headless chromium (the screenshot is not blank), every figure it names is embedded and decodes
# to a PNG that is not blank, and the page states the outcome of summary.json, the version and
# the settings; a directory of no known kind is refused with a message.
set -euo pipefail

bin="${EXOREHAB_BIN:?EXOREHAB_BIN must point to the exorehab executable}"
source_dir="${EXOREHAB_SOURCE_DIR:?EXOREHAB_SOURCE_DIR must point to the repository}"
python=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

if ! "$python" -c "import matplotlib, numpy" 2>/dev/null; then
  echo "SKIP: $python lacks matplotlib or numpy (Debian: python3-matplotlib python3-numpy)"
  exit 77
fi
if ! command -v chromium >/dev/null; then
  echo "SKIP: no chromium to render the page (Debian: chromium; scripts/setup-deps.sh)"
  exit 77
fi

"$bin" walk --strategy op --steps 2 --pace patient:0.8,1.2 -o "$work/walk" >/dev/null
"$bin" map --strategy op --magnitudes 1.0,2.0 --durations 300 --steps 2 --jobs 2 \
  -o "$work/map" >/dev/null 2>&1
cat >"$work/tiny.yaml" <<'SPEC'
name: tiny
cases: 2
seed: 3
steps: 2
strategies: [op, tr]
push: {probability: 0.5, step: 1}
SPEC
"$bin" campaign "$work/tiny.yaml" -o "$work/campaign" --jobs 2 >"$work/campaign.txt" 2>&1 \
  || { echo "campaign failed:"; cat "$work/campaign.txt"; exit 1; }

# check_page KIND REPORT_DIR RUN_DIR: the page, its figures, its screenshot.
check_page() {
  local kind="$1" report="$2" run="$3"
  test -s "$report/index.html" || { echo "$kind: no index.html"; exit 1; }
  chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1100,1600 \
    --screenshot="$work/$kind.png" "file://$report/index.html" >/dev/null 2>&1 \
    || { echo "$kind: chromium could not render the page"; exit 1; }
  "$python" - "$kind" "$report/index.html" "$run" "$work/$kind.png" <<'PY'
import base64, io, json, os, re, sys
import matplotlib.image as image
kind, page_path, run, screenshot = sys.argv[1:]
page = open(page_path).read()

def not_blank(png_bytes, what):
    pixels = image.imread(io.BytesIO(png_bytes), format="png")[..., :3]
    spread = float(pixels.std())
    if spread < 0.02:
        sys.exit(f"{kind}: {what} is blank (pixel standard deviation {spread:.4f})")
    return pixels

shot = not_blank(open(screenshot, "rb").read(), "the screenshot")
named = re.findall(r'<img [^>]*data-figure="([^"]+)"[^>]*src="([^"]+)"', page)
expected = {"walk": {"walk", "steps", "transfer"}, "map": {"map"}, "campaign": {"rates"}}[kind]
if {name for name, _ in named} != expected:
    sys.exit(f"{kind}: figures {sorted(n for n, _ in named)}, expected {sorted(expected)}")
for name, src in named:
    if src.startswith("data:image/png;base64,"):
        data = base64.b64decode(src.split(",", 1)[1])
    else:  # a figure beside the page
        path = os.path.join(os.path.dirname(page_path), src)
        if not os.path.isfile(path):
            sys.exit(f"{kind}: figure {name} names {src}, which does not exist")
        data = open(path, "rb").read()
    pixels = not_blank(data, f"figure {name}")
    if min(pixels.shape[:2]) < 200:
        sys.exit(f"{kind}: figure {name} is only {pixels.shape[1]} x {pixels.shape[0]} pixels")
if "exorehab 0." not in page:
    sys.exit(f"{kind}: the page does not state the version")
if kind in ("walk", "campaign"):
    summary = json.load(open(os.path.join(run, "summary.json")))
if kind == "walk":
    if f'class="outcome-{summary["outcome"]}">{summary["outcome"]}<' not in page:
        sys.exit(f"walk: the page does not state the outcome {summary['outcome']}")
    if "controller.yaml" not in page or "simulator.yaml" not in page:
        sys.exit("walk: the settings are missing")
if kind == "campaign":
    rate = summary["strategies"]["op"]["overall"]["completion_rate"]
    if f"{100 * rate:.1f} %" not in page:
        sys.exit(f"campaign: OP's completion rate {100 * rate:.1f} % is not on the page")
if kind == "map":
    cells = sum(1 for line in open(os.path.join(run, "map.csv"))) - 1
    if page.count("<td><span class=\"outcome-") != cells:
        sys.exit(f"map: the grid does not show the {cells} cells of map.csv")
print(f"{kind}: page renders ({shot.shape[1]} x {shot.shape[0]}), {len(named)} figure(s) not blank")
PY
}

for kind in walk map campaign; do
  "$bin" report "$work/$kind" -o "$work/report_$kind" >"$work/out.txt" 2>&1 \
    || { echo "report $kind failed:"; cat "$work/out.txt"; exit 1; }
  check_page "$kind" "$work/report_$kind" "$work/$kind"
done

mkdir "$work/empty"
if "$bin" report "$work/empty" -o "$work/report_empty" >"$work/err.txt" 2>&1; then
  echo "a directory of no known kind was accepted"; exit 1
fi
grep -q "neither a walk" "$work/err.txt" || { echo "no message:"; cat "$work/err.txt"; exit 1; }
test ! -e "$work/report_empty/index.html" || { echo "a page was written for it"; exit 1; }
echo "report_html: ok"
