#!/bin/sh
# Does a net of default.toml keep issue 8's per-prefix rule and render at
# or below Owen-scrambled Sobol's error, over search seeds and efforts?
#   cargo build --release --examples && sh benches/peers/rule_render_scan.sh [SEEDS [EFFORTS]]
# SEEDS defaults to 12 (seeds 1..SEEDS), EFFORTS to "1 2 3 4". One line per
# (effort, seed): the render's RMSE over Sobol's at 4, 16, 64 and 256 spp
# (examples/render, 8 scrambles, mean), then per order (pairs, triples) the
# worst net-sum / Sobol'-sum over k = 1..m and the largest net-max minus
# Sobol'-max (`genmat compare --prefixes`), then "render" when the net is at
# or below 1.0 at 16, 64 and 256 spp and "rule" when both orders keep
# max <= Sobol's + 1 and sum <= 1.1x Sobol's at every k (integer check).
set -u
G=${GENMAT:-./target/release/genmat}
R=${RENDER:-./target/release/examples/render}
SEEDS=${1:-12}
EFFORTS=${2:-1 2 3 4}
DIR=$(mktemp -d)
for e in $EFFORTS; do
  for s in $(seq 1 "$SEEDS"); do
    net="$DIR/e$e.s$s.json"
    "$G" solve constraints/default.toml --seed "$s" --effort "$e" -o "$net" --quiet 2> /dev/null || { echo "effort $e seed $s: no net"; continue; }
    "$G" compare "$net" sobol --prefixes --json > "$DIR/c.json" 2> /dev/null
    r=$("$R" "$net" --seeds 8 | tail -4 | awk '{printf "%s ", $4}')
    rule=$(python3 -c '
import json, sys
rows = json.load(open(sys.argv[1]))["rows"]
out, kept = [], True
for o in (2, 3):
    rs = [r for r in rows if r["order"] == o]
    ratio = max(r["net_sum"] / r["base_sum"] for r in rs if r["base_sum"])
    excess = max(r["net_max"] - r["base_max"] for r in rs)
    kept &= all(r["net_max"] <= r["base_max"] + 1 and 10 * r["net_sum"] <= 11 * r["base_sum"] for r in rs)
    out.append("order %d %.3f +%d" % (o, ratio, excess))
print(" | ".join(out) + (" | rule" if kept else ""))' "$DIR/c.json")
    verdict=$(echo "$r" | awk '{print ($2 <= 1 && $3 <= 1 && $4 <= 1) ? " | render" : ""}')
    echo "effort $e seed $s: $r| $rule$verdict"
  done
done
rm -rf "$DIR"
