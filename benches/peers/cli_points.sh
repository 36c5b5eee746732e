#!/bin/sh
# Whole-process throughput of `genmat points` writing 2^24 points x 16 dims
# of f32le (1 GiB), beside dd writing the same number of bytes, 3 runs each.
#   cargo build --release && sh benches/peers/cli_points.sh [DIR]
# DIR (default /tmp) is where the files go; /dev/shm is memory, /tmp a disk.
set -eu
G=${GENMAT:-./target/release/genmat}
DIR=${1:-/tmp}
secs() { s=$(date +%s.%N); "$@"; e=$(date +%s.%N); echo "$e - $s" | bc; }
for r in none owen; do
  for dst in /dev/null "$DIR/genmat-points.bin"; do
    printf '%s -> %s:' "$r" "$dst"
    for _ in 1 2 3; do
      [ "$dst" = /dev/null ] || rm -f "$dst"
      printf ' %s' "$(secs sh -c "$G points --sobol -n 16777216 --dims 0-15 --format f32le --randomize $r > $dst")"
    done
    echo ' s'
  done
done
printf 'dd -> %s:' "$DIR/dd.bin"
for _ in 1 2 3; do
  rm -f "$DIR/dd.bin"
  printf ' %s' "$(secs dd if=/dev/zero of="$DIR/dd.bin" bs=4M count=256 status=none)"
done
echo ' s'
rm -f "$DIR/genmat-points.bin" "$DIR/dd.bin"
