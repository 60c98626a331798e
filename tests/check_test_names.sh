#!/usr/bin/env bash
# Every Catch2 test name must survive CTest's discovery: a ';' splits a name in two and an
# unbalanced '[' or ']' merges the rest of the list into one name; either way ctest then runs a
# filter that matches nothing, and that test passes without running. Usage: check_test_names.sh
# PROGRAM...
status=0
for program in "$@"; do
  names=$("$program" --list-test-names-only) || true
  [[ -n $names ]] || { echo "$program lists no tests"; status=1; }
  if grep -n '[][;]' <<<"$names"; then
    echo "^ in $program: test names with ';', '[' or ']' (CTest would cut them)"
    status=1
  fi
done
exit $status
