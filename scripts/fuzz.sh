#!/usr/bin/env bash
# Runs every reader's libFuzzer target for SECONDS each (make fuzz; docs/reliability.md).
#   scripts/fuzz.sh BUILD_DIR SECONDS [TARGET...]   (no TARGET: all of them)
# Each target keeps its working corpus in BUILD_DIR/fuzz-corpus/<target> (it grows from run to
# run) and reads the seeds the repository holds (fuzz/corpus/<kind>, the examples, the shipped
# mappings) and, when present, the real files of ../shared/data (read, never copied).
# A finding (a crash, a sanitizer report, a timeout, memory past the limit) stops the run with
# the target's exit status; the input is saved as BUILD_DIR/fuzz-findings/<target>-*.
# Prints the executions per target and in all.
set -uo pipefail
build="$1"
seconds="${2:-60}"
shift 2 || true
only=" $* "
root="$(cd "$(dirname "$0")/.." && pwd)"
shared="$root/../shared/data"
fuzz="$build/fuzz"
findings="$build/fuzz-findings"
mkdir -p "$findings" "$build/fuzz-seeds/mapping"
# Leaks inside third-party libraries are theirs (scripts/lsan.supp says which and why).
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp print_suppressions=0"

# The shipped marker mappings, as files.
for m in $("$build/bin/manikin" mapping 2>/dev/null | awk 'NR>1 && $1 !~ /:/ {print $1}'); do
  "$build/bin/manikin" mapping "$m" > "$build/fuzz-seeds/mapping/$m.yaml" 2>/dev/null || rm -f "$build/fuzz-seeds/mapping/$m.yaml"
done

# target, max_len, seed folders
targets=(
  "fuzz_scenario 8192 $root/fuzz/corpus/scenario $root/examples/paper $root/examples/office $root/examples/maintenance $root/examples/kitchen"
  "fuzz_study 4096 $root/examples/studies"
  "fuzz_mapping 4096 $build/fuzz-seeds/mapping"
  "fuzz_mesh 65536 $root/fuzz/corpus/mesh"
  "fuzz_c3d 100000 $shared/mocap/c3d"
  "fuzz_mocap_text 8192 $root/fuzz/corpus/mocap_text"
  "fuzz_mocap_datagram 4096 $root/fuzz/corpus/datagram"
  "fuzz_studio 2048 $root/fuzz/corpus/studio"
  "fuzz_ansur 8192 $root/fuzz/corpus/ansur $shared/anthropometry"
  "fuzz_opensim 8192 $root/fuzz/corpus/mot"
  "fuzz_urdf 16384 $root/fuzz/corpus/urdf"
)
total=0
status=0
printf '%-22s %12s %8s %s\n' target executions per_s result
for line in "${targets[@]}"; do
  read -r target max_len seeds <<<"$line"
  [ "$only" = "  " ] || [[ "$only" == *" $target "* ]] || continue
  corpus="$build/fuzz-corpus/$target"
  mkdir -p "$corpus"
  dirs=()
  for d in $seeds; do [ -d "$d" ] && dirs+=("$d"); done
  log="$build/fuzz-$target.log"
  "$fuzz/$target" -max_total_time="$seconds" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$findings/$target-" "$corpus" "${dirs[@]}" >"$log" 2>&1
  rc=$?
  runs=$(grep -a 'stat::number_of_executed_units' "$log" | awk '{print $2}' | tail -1)
  runs=${runs:-0}
  total=$((total + runs))
  result="no finding"
  if [ $rc -ne 0 ]; then
    result="FINDING (exit $rc): see $log"
    status=$rc
  fi
  printf '%-22s %12s %8s %s\n' "$target" "$runs" "$((runs / seconds))" "$result"
done
printf '%-22s %12s\n' "in all" "$total"
exit $status
