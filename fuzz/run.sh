#!/usr/bin/env bash
# Runs each mesh-reader fuzzer for a bounded time: bash fuzz/run.sh BIN_DIR SECONDS
# Corpus: build-fuzz/corpus/<reader> (seeded from fuzz/corpus_seed/<reader>); crashing inputs are
# saved to fuzz/regressions/<reader>/ (tests/io feeds them to the readers). Exits non-zero if a
# fuzzer found a crash, a leak or a timeout.
set -u
if [ $# -ne 2 ]; then
  echo "usage: $0 BIN_DIR SECONDS" >&2
  exit 2
fi
bin_dir=$(cd "$1" && pwd) || exit 2
seconds=$2
root=$(cd "$(dirname "$0")/.." && pwd)
status=0
for reader in ${GG_FUZZ_READERS:-obj ply gltf}; do
  fuzzer="$bin_dir/fuzz_$reader"
  if [ ! -x "$fuzzer" ]; then
    echo "missing $fuzzer" >&2
    exit 2
  fi
  corpus="$root/build-fuzz/corpus/$reader"
  crashes="$root/fuzz/regressions/$reader"
  mkdir -p "$corpus" "$crashes"
  cp -n "$root/fuzz/corpus_seed/$reader/"* "$corpus/" 2>/dev/null || true
  echo "== fuzz_$reader for ${seconds}s (corpus $corpus)"
  log="$root/build-fuzz/fuzz_$reader.log"
  "$fuzzer" "$corpus" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$crashes/" >"$log" 2>&1
  rc=$?
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb|cov:" "$log" | tail -3
  if [ $rc -ne 0 ]; then
    echo "fuzz_$reader FAILED (exit $rc); input saved under $crashes; see $log" >&2
    grep -E "ERROR|SUMMARY|runtime error" "$log" | head -5 >&2
    status=1
  fi
done
exit $status
