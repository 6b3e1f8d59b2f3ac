#!/bin/sh
# Run each libFuzzer target RUNS times (at most FUZZ_TIME seconds each) on
# its committed seed corpus, and print the executions in total:
#   tools/fuzz.sh RUNS TARGET...        (targets as build/fuzz/fuzz_TARGET)
# New inputs go to build/fuzz/corpus/TARGET, never into the committed seeds.
# Fails on any crash, leak or timeout, or if fewer than FUZZ_MIN executions
# were done in total.
set -u
runs=$1
shift
: "${FUZZ_TIME:=120}"
: "${FUZZ_MIN:=0}"

total=0
failed=0
for t in "$@"; do
	work=build/fuzz/corpus/$t
	log=build/fuzz/$t.log
	mkdir -p "$work"
	build/fuzz/fuzz_"$t" -runs="$runs" -max_total_time="$FUZZ_TIME" -timeout=10 \
		-rss_limit_mb=2048 -print_final_stats=1 \
		-artifact_prefix=build/fuzz/"$t"- "$work" "tests/fuzz/corpus/$t" >"$log" 2>&1
	rc=$?
	n=$(sed -n 's/^stat::number_of_executed_units: *\([0-9]*\).*/\1/p' "$log" | tail -n 1)
	n=${n:-0}
	total=$((total + n))
	if [ "$rc" -ne 0 ]; then
		echo "FAIL fuzz_$t (exit $rc); log: $log"
		tail -n 40 "$log"
		failed=$((failed + 1))
	else
		echo "ok   fuzz_$t: $n runs"
	fi
done
echo "fuzz: $total executions, $failed target(s) failed"
if [ "$total" -lt "$FUZZ_MIN" ]; then
	echo "fuzz: fewer than $FUZZ_MIN executions" >&2
	exit 1
fi
[ "$failed" -eq 0 ]
