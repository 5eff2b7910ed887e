#!/usr/bin/env bash
# Medians of alternated rounds: each round runs the stuffed-pillow benchmark (the machine's yardstick:
# these shared machines vary by up to 40% from one hour to the next) and then create with its fit on the
# six hand-drawn strokes, so both see the same minutes.
#   bash perf/create-rounds.sh [ROUNDS=3] [VERTICES=2000,30000,250000] [BUILD_DIR=build] [OUT_DIR]
# Raw output of every round goes to OUT_DIR (default: a fresh temporary folder); the medians to stdout.
set -euo pipefail
# ROUNDS=0 summarizes the raw output already in OUT_DIR.
rounds="${1:-3}"
vertices="${2:-2000,30000,250000}"
build="${3:-build}"
out="${4:-$(mktemp -d)}"
mkdir -p "$out"
bench="$build/perf/plushie_bench"
for r in $(seq 1 "$rounds"); do
  echo "round $r of $rounds" >&2
  "$bench" --stuffed --solver admm > "$out/stuffed-$r.txt"
  "$bench" --create hand-drawn --vertices "$vertices" > "$out/create-$r.txt"
done
median() { sort -n | awk '{ a[NR] = $1 } END { print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }
[ "$rounds" -gt 0 ] || rounds=$(ls "$out"/create-*.txt | wc -l)
echo "raw output: $out"
echo "pillow (admm): median ms over $rounds rounds"
for scene in $(awk 'NR > 1 { print $1 }' "$out/stuffed-1.txt"); do
  printf '  %-12s %8s ms\n' "$scene" "$(cat "$out"/stuffed-*.txt | awk -v s="$scene" '$1 == s { print $4 }' | median)"
done
echo "create with its fit, hand-drawn: median ms over $rounds rounds (vertices, fit steps, converged from round 1)"
awk 'NR > 1 { print $1, $3, $5, $8 }' "$out/create-1.txt" | while read -r stroke n fits conv; do
  ms=$(cat "$out"/create-*.txt | awk -v s="$stroke" -v n="$n" '$1 == s && $3 == n { print $4 }' | median)
  printf '  %-8s %8s vertices %3s steps %-4s %8s ms\n' "$stroke" "$n" "$fits" "$conv" "$ms"
done
