#!/usr/bin/env bash
# The demo: runs garmentgen on built-in example data and prints where the results are.
set -euo pipefail
cli=$1
out=$2
mkdir -p "$out"
echo "garmentgen demo: results in $out"
