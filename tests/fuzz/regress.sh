#!/bin/sh
# Usage: regress.sh TRAJOPT CASE [--no-memory-limit]
# One reproducer of a crash or hang found by fuzzing the scenario readers (tests/fuzz/README.md):
# `trajopt check` must exit 2 within the time limit, under a memory limit, with a message that
# names the file and line (the expected text below); never crash, hang or exhaust memory.
set -u
exe=$1
name=$2
memory_limit=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
cases=$here/regressions
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [ "$name" = threads_address_limit ]; then
  # 300 chains on 300 threads under an address-space limit: threads that cannot start are fewer
  # threads (same result), never an abort. The limit leaves room to load, not for 300 stacks.
  [ "$memory_limit" = --no-memory-limit ] && { echo "skipped under the sanitizers"; exit 0; }
  (ulimit -v 1500000
   timeout 100 "$exe" run "$here/../../scenarios/mav_baseline.yaml" --threads 300 --out "$tmp/out" --quiet \
     --set optimiser.chains=300 --set optimiser.max_evaluations=1200) > "$tmp/err" 2>&1
  rc=$?
  case $rc in
    0|1) echo "ok $name: exit $rc" ;;
    *) echo "FAIL $name: exit $rc (0 or 1 expected): $(head -c 2000 "$tmp/err")"; exit 1 ;;
  esac
  exit 0
fi
cmd=check
case $name in
  yaml_stray_comma)
    input=$cases/yaml_stray_comma.yaml
    expect="yaml_stray_comma.yaml:1: YAML syntax error: unexpected ','" ;;
  yaml_tagged_stray_comma)
    input=$cases/yaml_tagged_stray_comma.yaml
    expect="yaml_tagged_stray_comma.yaml:1: YAML syntax error: unexpected ','" ;;
  yaml_stray_comma_second_document)
    input=$cases/yaml_stray_comma_second_document.yaml
    expect="yaml_stray_comma_second_document.yaml:3: YAML syntax error: unexpected ','" ;;
  yaml_alias_bomb)
    input=$cases/yaml_alias_bomb.yaml
    expect="yaml_alias_bomb.yaml:6: more than 200000 values (after expanding aliases)" ;;
  yaml_recursive_alias)
    input=$cases/yaml_recursive_alias.yaml
    expect="yaml_recursive_alias.yaml:2: alias *a is inside the node its anchor names" ;;
  include_dev_zero)
    input=$cases/include_dev_zero.yaml
    expect="include_dev_zero.yaml:2: include: '/dev/zero' is not a regular file (a device)" ;;
  thrust_table_dev_zero)
    input=$cases/thrust_table_dev_zero.yaml
    expect="thrust_table_dev_zero.yaml:11: vehicle.stages.1.thrust_table: table file '/dev/zero' is not a regular file (a device)" ;;
  include_fifo)
    mkfifo "$tmp/fifo.yaml"
    input=$tmp/include_fifo.yaml
    printf 'name: x\ninclude: fifo.yaml\n' > "$input"
    expect="include_fifo.yaml:2: include: '$tmp/fifo.yaml' is not a regular file (a FIFO)" ;;
  ini_long_line)
    input=$tmp/long_line.ini
    { echo '[s]'; printf 'k = '; head -c 1100000 /dev/zero | tr '\0' x; echo; } > "$input"
    expect="long_line.ini:2: line is longer than 1 MiB" ;;
  ini_deep_key)
    input=$tmp/deep_key.ini
    awk 'BEGIN { s = "a"; for (i = 0; i < 20000; i++) s = s ".a"; print s " = 1" }' > "$input"
    expect="deep_key.ini:1: key 'a.a.a." ;;
  file_too_large)
    input=$tmp/large.yaml
    head -c 17000000 /dev/zero > "$input"
    expect="large.yaml: is larger than 16 MiB" ;;
  *) echo "regress.sh: unknown case '$name'" >&2; exit 2 ;;
esac

# Bound what a failure can cost the machine (not under AddressSanitizer, which reserves terabytes).
[ "$memory_limit" = --no-memory-limit ] || ulimit -v 2000000
timeout 20 "$exe" $cmd "$input" > "$tmp/out" 2> "$tmp/err"
rc=$?
err=$(cat "$tmp/err")
if [ $rc -eq 124 ]; then echo "FAIL $name: no answer within 20 s (hang)"; exit 1; fi
if [ $rc -ne 2 ]; then echo "FAIL $name: exit $rc, expected 2; stderr: $err" | head -c 2000; echo; exit 1; fi
if [ -s "$tmp/out" ]; then echo "FAIL $name: wrote to stdout"; exit 1; fi
case $err in
  *"$expect"*) echo "ok $name: $err" | head -c 400; echo ;;
  *) echo "FAIL $name: expected a message containing: $expect"; echo "got: $err" | head -c 2000; echo; exit 1 ;;
esac
