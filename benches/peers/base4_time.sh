#!/bin/sh
# Can default.toml's time triple live beside a base-4 pixel + lens block?
#   cargo build --release --examples && sh benches/peers/base4_time.sh [DIR]
# Fixes pixel + lens to DigitalNet::base4_pairs at m = 16 (I, P, T, P·T, as
# MatBuilder text from examples/base4_pairs), keeps default.toml's time
# triple (pixel_x, pixel_y, time: t <= 1 at every prefix), and asks in turn
# for one more pair, (lens_u, time) or (lens_v, time), at t <= T. The
# solver answers "infeasible" (exit 3) or finds a net (exit 0); a bound one
# below the smallest feasible one is proved impossible.
set -u
G=${GENMAT:-./target/release/genmat}
DIR=${1:-$(mktemp -d)}
mkdir -p "$DIR"
./target/release/examples/base4_pairs 16 "$DIR" > /dev/null || exit 1
spec() { # $1 = lens dim, $2 = t
  cat constraints/default.toml
  for f in pixel_x:i pixel_y:p lens_u:t lens_v:pt; do
    printf '\n[[fixed]]\ndim = "%s"\nmatrix = { file = "%s.txt" }\n' "${f%:*}" "${f#*:}"
  done
  printf '\n[[net]]\ndims = ["%s", "time"]\nt = %s\n' "$1" "$2"
}
for case in lens_u:11 lens_u:12 lens_v:13 lens_v:14; do
  d=${case%:*}
  t=${case#*:}
  spec "$d" "$t" > "$DIR/time_$d.toml"
  printf '(%s, time) t <= %s: ' "$d" "$t"
  "$G" solve "$DIR/time_$d.toml" -o "$DIR/time_$d.json" --time-limit 5 > /dev/null 2> "$DIR/err"
  rc=$?
  echo "exit $rc"
  [ $rc -eq 3 ] && sed 's/^/    /' "$DIR/err"
done
