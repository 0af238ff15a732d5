#!/usr/bin/env bash
# Runs every cargo-fuzz target for a bounded time on the stable toolchain
# (no sanitizer: `-s none`) and reports executions and crashes per target.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]
#
# Needs `cargo install cargo-fuzz`. Seed corpora live in fuzz/corpus/<target>/
# (kept in the repository); new inputs found during a run are written to a
# scratch copy, so the kept corpus only changes when you copy them in.
set -euo pipefail
cd "$(dirname "$0")/../fuzz"
secs=${1:-60}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  mapfile -t targets < <(cargo fuzz list)
fi
cargo fuzz build -s none --release
status=0
printf '%-16s %12s %8s %s\n' target executions seconds result
for t in "${targets[@]}"; do
  scratch=$(mktemp -d)
  cp -r "corpus/$t/." "$scratch/" 2>/dev/null || true
  log=$(mktemp)
  if cargo fuzz run -s none --release "$t" "$scratch" -- -max_total_time="$secs" -print_final_stats=1 >"$log" 2>&1; then
    result=ok
  else
    result="CRASH (see fuzz/artifacts/$t/)"
    status=1
  fi
  execs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
  printf '%-16s %12s %8s %s\n' "$t" "${execs:-?}" "$secs" "$result"
  rm -rf "$scratch" "$log"
done
exit $status
