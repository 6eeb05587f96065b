#!/usr/bin/env bash
# `mpirun --oversubscribe -np 3 skein sweep ...` (rank 0 hands out, 2 workers) and
# `skein sweep --jobs 2 ...` give byte-identical sweep.csv; `mpirun -np 1` is refused (exit 2).
#   tests/sweep/mpi_sweep_test.sh SKEIN MPIEXEC
set -euo pipefail
skein=$1
mpiexec=${2:-mpirun}
# OpenMPI refuses root unless told (CI runs as root); harmless otherwise
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# containers often lack the shared-memory single-copy mechanism: plain copies
export OMPI_MCA_btl_vader_single_copy_mechanism=none
# Under the sanitizer job (scripts/sanitize.sh): OpenMPI 4.1 keeps what MPI_Init allocated past
# MPI_Finalize, from uninstrumented, dlopen'ed components whose one-frame stacks LeakSanitizer
# cannot name, so no suppression matches them (measured: 117 kB in 3354 allocations per rank).
# Leak checking is therefore off for the MPI ranks only; the sweep's own code (the engine minus the
# MPI loop, the records, the report) is leak-checked by the local-pool tests SweepCli.*.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
args=(sweep scenarios/case3.yaml --seeds 1..6 --set duration_s=8 --set 'timeline=[]'
      --set 'success={targets: []}' --quiet --no-plots)
"$mpiexec" --oversubscribe -np 3 "$skein" "${args[@]}" --out "$tmp/mpi" > "$tmp/mpi.log" 2>&1 ||
  { cat "$tmp/mpi.log"; echo "FAIL: the MPI sweep exited $?"; exit 1; }
"$skein" "${args[@]}" --jobs 2 --out "$tmp/local" > "$tmp/local.log" 2>&1 ||
  { cat "$tmp/local.log"; echo "FAIL: the local sweep failed"; exit 1; }
rows=$(($(wc -l < "$tmp/mpi/sweep.csv") - 1))
[ "$rows" -eq 12 ] || { echo "FAIL: $rows rows in the MPI sweep.csv, expected 12"; exit 1; }
cmp "$tmp/mpi/sweep.csv" "$tmp/local/sweep.csv" ||
  { diff "$tmp/mpi/sweep.csv" "$tmp/local/sweep.csv" | head; echo "FAIL: sweep.csv differs"; exit 1; }
grep -q "engine: MPI, 2 worker ranks" "$tmp/mpi/sweep.md" || { cat "$tmp/mpi/sweep.md"; echo "FAIL: sweep.md does not name the MPI engine"; exit 1; }
set +e
"$mpiexec" --oversubscribe -np 1 "$skein" "${args[@]}" --out "$tmp/one" > "$tmp/one.log" 2>&1
rc=$?
set -e
[ "$rc" -ne 0 ] || { cat "$tmp/one.log"; echo "FAIL: one rank was accepted"; exit 1; }
grep -q "mpirun -np 1: the MPI engine needs at least 2 ranks" "$tmp/one.log" ||
  { cat "$tmp/one.log"; echo "FAIL: no reason given for one rank"; exit 1; }
[ ! -e "$tmp/one" ] || { echo "FAIL: one rank created its folder"; exit 1; }
echo "PASS: MPI (3 ranks) and local (2 jobs) sweep.csv identical (12 runs); -np 1 refused"
