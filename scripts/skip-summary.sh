#!/usr/bin/env bash
# Run by `make test` after ctest: how many tests skipped and why, one line per reason, so that a
# green run with many skips is visible. Reads ctest's log (Testing/Temporary/LastTest.log): a
# skipped test's output has googletest's "<file>:<line>: Skipped", the message, then
# "[  SKIPPED ] <test>". Then a closing line "tests: P passed, F failed, S skipped" (failed: every
# test that ctest neither passed nor skipped; it writes "Test Passed." or, for a skip, "Skip
# regular expression found"). Informational only: always exits 0 (the Makefile keeps ctest's status).
log=${1:-Testing/Temporary/LastTest.log}
if [ ! -f "$log" ]; then
  echo "skip summary: no ctest log at $log"
  exit 0
fi
counts=$(mktemp)
reasons=$(awk -v counts="$counts" '
  /^[0-9]+\/[0-9]+ Testing: / { ++tests; grab = 0; next }
  /: Skipped$/ { grab = 1; reason = ""; next }
  grab && /^\[  SKIPPED \] / { print (reason == "" ? "(no message)" : reason); ++skipped; grab = 0; next }
  grab && reason == "" && NF > 0 { reason = $0 }
  /^Test Passed\./ { ++ok }
  /^Skip regular expression found/ { ++okSkipped }
  END { failed = tests - ok - okSkipped; print tests + 0, skipped + 0, tests - failed - skipped, failed > counts }
' "$log" | sort | uniq -c | sort -rn)
read -r tests skipped passed failed < "$counts"
rm -f "$counts"
echo "skipped: ${skipped:-0} of ${tests:-0} tests"
if [ -n "$reasons" ]; then
  while read -r n reason; do printf '  %4d  %s\n' "$n" "$reason"; done <<< "$reasons"
fi
# The closing line: ctest counts a googletest skip as passed (with a skip reason); here it is a skip.
echo "tests: ${passed:-0} passed, ${failed:-0} failed, ${skipped:-0} skipped"
exit 0
