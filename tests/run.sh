#!/bin/sh
# Run cmocka test programs and print one aggregate line over all of them:
#   N passed, N failed
# Environment:
#   QEMU_RUN        prefix for every program (e.g. qemu-aarch64); empty natively
#   VOX_TIME_SCALE  multiplies every timeout (default 1, or 10 under QEMU_RUN)
#   VOX_RESULTS     if set, "passed failed" is appended to this file (for .ci/run)
set -u

QEMU_RUN=${QEMU_RUN:-}
if [ -n "$QEMU_RUN" ]; then
	: "${VOX_TIME_SCALE:=10}"
	# LeakSanitizer needs ptrace, which qemu-user cannot give it.
	export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
else
	: "${VOX_TIME_SCALE:=1}"
fi
export VOX_TIME_SCALE QEMU_RUN
limit=$((120 * VOX_TIME_SCALE))

passed=0
failed=0
for t in "$@"; do
	log=$(mktemp)
	t0=$(date +%s)
	# shellcheck disable=SC2086
	timeout "$limit" $QEMU_RUN "$t" >"$log" 2>&1
	rc=$?
	secs=$(($(date +%s) - t0))
	p=$(sed -n 's/^\[  PASSED  \] \([0-9][0-9]*\) test(s)\..*/\1/p' "$log" | tail -n 1)
	f=$(sed -n 's/^\[  FAILED  \] \([0-9][0-9]*\) test(s), listed below:.*/\1/p' "$log" | tail -n 1)
	p=${p:-0}
	f=${f:-0}
	if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then
		# crashed, timed out or a sanitizer stopped it: count it as a failure
		f=1
	fi
	if [ "$f" -ne 0 ]; then
		echo "FAIL $t (exit $rc, ${secs} s)"
		cat "$log"
	else
		echo "ok   $t: $p passed (${secs} s)"
	fi
	passed=$((passed + p))
	failed=$((failed + f))
	rm -f "$log"
done
[ -n "${VOX_RESULTS:-}" ] && echo "$passed $failed" >>"$VOX_RESULTS"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
