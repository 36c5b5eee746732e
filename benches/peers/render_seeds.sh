#!/bin/sh
# The render's verdict over search seeds: examples/render (Owen-scrambled
# per pixel, 8 scrambles each) for nets of the bundled scenes and of
# variants of default.toml, each solved with seeds 1-4, beside
# Owen-scrambled Sobol' in the same run.
#   cargo build --release --examples && sh benches/peers/render_seeds.sh [DIR]
# Prints one line per spec and seed: the net's RMSE over Sobol's at 4, 16,
# 64 and 256 samples per pixel (mean over the 8 scrambles), then whether
# its pairs and triples keep issue 8's per-prefix rule (max <= Sobol's + 1,
# sum <= 1.1x Sobol's at every k; `genmat compare --prefixes`).
set -u
G=${GENMAT:-./target/release/genmat}
R=./target/release/examples/render
DIR=${1:-$(mktemp -d)}
mkdir -p "$DIR"
scene='dims = ["pixel_x", "pixel_y", "lens_u", "lens_v", "time", "light_u", "light_v"]'
printf 'm = 16\nrows = 32\n%s\n' "$scene" > "$DIR/unconstrained.toml"
cp constraints/default.toml constraints/pathtracer.toml "$DIR/"
for w in 1 0.25; do
  (cat constraints/default.toml; printf '\n[merit]\norders = [2, 3, 4]\nweights = [1, 1, %s]\n' $w) > "$DIR/default_order4_w$w.toml"
done
rule() {
  python3 -c '
import json, sys
rows = json.load(open(sys.argv[1]))["rows"]
bad = [r for r in rows if r["order"] <= 3 and (r["net_max"] > r["base_max"] + 1 or 10 * r["net_sum"] > 11 * r["base_sum"])]
print("rule kept" if not bad else "rule broken at %d of %d" % (len(bad), len(rows)))' "$1"
}
for f in default pathtracer default_order4_w1 default_order4_w0.25 unconstrained; do
  for s in 1 2 3 4; do
    "$G" solve "$DIR/$f.toml" --seed $s -o "$DIR/$f.$s.json" --quiet 2> /dev/null || { echo "$f seed $s: no net"; continue; }
    "$G" compare "$DIR/$f.$s.json" sobol --prefixes --json > "$DIR/c.json" 2> /dev/null
    r=$("$R" "$DIR/$f.$s.json" | tail -4 | awk '{printf "%s ", $4}')
    echo "$f seed $s: $r| $(rule "$DIR/c.json")"
  done
done
