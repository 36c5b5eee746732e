#!/bin/sh
# Regenerates every picture under docs/ from the committed specs (run from
# the repository root; about a minute on two cores). The figures quoted in
# README.md come from these runs.
set -eu
g="cargo run --release --quiet --"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The bundled path tracer's pairs, named by its spec.
$g solve constraints/default.toml --quiet -o "$tmp/default.json"
$g plot "$tmp/default.json" --t-heatmap -o docs/t_heatmap_default.svg
$g plot --sobol --dims 0,1 --m 6 --shape 2,4 -o docs/sobol_0_1_shape_2_4.svg

# Work-precision on the 7-D scene, laid out as constraints/pathtracer.toml
# names its dimensions: the designed net against Sobol' and the baselines.
$g solve constraints/pathtracer.toml --quiet -o "$tmp/pathtracer.json"
cat > "$tmp/scene.toml" <<TOML
samplers = ["random", "halton", "sobol", "sobol-owen"]
matrices = ["pathtracer.json"]
randomize = ["owen"]
integrands = ["scene"]
scene_spec = "$PWD/constraints/pathtracer.toml"
TOML
$g report "$tmp/scene.toml" --quiet -o "$tmp/scene"
cp "$tmp/scene/scene_d13_time.svg" docs/scene_pathtracer_time.svg
cp "$tmp/scene/scene_d13_n.svg" docs/scene_pathtracer_n.svg

# The smooth and the discontinuous 2-D cases of the default study.
cat > "$tmp/two.toml" <<TOML
integrands = ["gaussian", "heaviside"]
dims = [2]
TOML
$g report "$tmp/two.toml" --quiet -o "$tmp/two"
cp "$tmp/two/gaussian_d2_n.svg" "$tmp/two/heaviside_d2_n.svg" docs/
