#!/usr/bin/env bash
# scripts/compare-viewfactors: a matrix against itself differs by 0; a malformed value or a
# short row stops it with the file, the line and what is wrong (exit non-zero, nothing on
# stdout); a file that is not a view-factor matrix is refused.
set -u
script="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
printf 'surface,area,a,b\na,1,0,1\nb,1,1,0\n' > "$dir/ref.csv"
printf 'surface,area,a,b\na,1,0,1\nb,1,x,0\n' > "$dir/bad.csv"
printf 'surface,area,a,b\na,1,0,1\nb,1,1\n' > "$dir/short.csv"
printf 'name,value\nq,1\n' > "$dir/other.csv"
fail() { echo "FAIL: $*"; exit 1; }
out=$(python3 "$script" "$dir/ref.csv" "$dir/ref.csv") || fail "self-comparison exited $?"
[[ "$out" == *"max |dF| 0.00e+00, RMS 0.00e+00"* ]] || fail "self-comparison: $out"
for f in bad short other; do
  if out=$(python3 "$script" "$dir/ref.csv" "$dir/$f.csv" 2>"$dir/err"); then fail "$f accepted"; fi
  [[ -z "$out" ]] || fail "$f: partial output: $out"
  err=$(cat "$dir/err")
  case $f in
    bad) [[ "$err" == *"bad.csv:3:"* ]] || fail "bad: $err" ;;
    short) [[ "$err" == *"short.csv:3: 1 values for 2 surfaces"* ]] || fail "short: $err" ;;
    other) [[ "$err" == *"other.csv: not a view-factor matrix"* ]] || fail "other: $err" ;;
  esac
done
echo "compare-viewfactors: ok"
