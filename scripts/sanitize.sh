#!/usr/bin/env bash
# Sanitizer job (docs/fuzzing.md): builds everything but the benchmarks in build-asan/ with gcc,
# ASan + UBSan (+ float-cast-overflow), no recovery, -O1 -g and assertions on (Debug), then runs
# the unit and integration tests there. Any sanitizer finding fails the script.
# The recipe is the CMake preset `asan-ubsan` (CMakePresets.json): its configure preset holds the
# build (gcc, Debug, SKEIN_SANITIZE=ON, no benchmarks), its test preset the labels, the timeout and
# the ASAN/UBSAN/LSAN options, which this script reads from there; it adds the build folder,
# ccache, the job count and the check of the test log below. By hand, `cmake --preset asan-ubsan`,
# `cmake --build build-asan -j2` and `ctest --preset asan-ubsan` run the same tests.
#   scripts/sanitize.sh              configure + build + ctest -L "unit|integration"
#   SKEIN_ASAN_DIR=dir               build folder (default: build-asan)
#   SKEIN_JOBS=n                     build and test jobs (default: nproc)
#   SKEIN_SANITIZE_TESTS=regex       ctest -R filter (default: all unit|integration tests)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
build_dir="${SKEIN_ASAN_DIR:-build-asan}"
jobs="${SKEIN_JOBS:-$(nproc)}"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$here}"

launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi

# The test preset's environment, labels and timeout. Its options make any finding fatal: halt at
# the first report, with its stack; LeakSanitizer works in this container (ptrace is allowed), so
# leaks count too, except leaks inside uninstrumented dependencies (assimp's error paths), each
# explained in tests/fuzz/lsan.supp; the fuzz regression inputs run here too. They are exported
# for the build as well, because gtest_discover_tests runs every test binary once at build time.
# (ctest --preset is not used: with a --test-dir other than the preset's folder, ctest 3.25 writes
# its log into the preset's folder.)
preset="$(python3 - "$here" <<'EOF_PY'
import json, shlex, sys
here = sys.argv[1]
p = next(t for t in json.load(open(f"{here}/CMakePresets.json"))["testPresets"]
         if t["name"] == "asan-ubsan")
for k, v in p["environment"].items():
    print(f"export {k}={shlex.quote(v.replace('${sourceDir}', here))}")
print(f"labels={shlex.quote(p['filter']['include']['label'])}")
print(f"exclude={shlex.quote(p['filter'].get('exclude', {}).get('name', ''))}")
print(f"timeout={int(p['execution']['timeout'])}")
EOF_PY
)"
eval "$preset"
# the recursive-feasibility tests draw 200 instances each in Release; 20 here (the code paths are
# the same, ~1.7 s an instance under ASan; tests/controller/recursive_feasibility_support.h)
export SKEIN_RF_INSTANCES="${SKEIN_RF_INSTANCES:-20}"

t0=$(date +%s)
echo "[sanitize] configuring $build_dir (cmake --preset asan-ubsan: gcc, Debug, SKEIN_SANITIZE=ON, no benchmarks)"
nice -n 10 cmake --preset asan-ubsan -B "$build_dir" "${launcher[@]}" >/dev/null
echo "[sanitize] building with $jobs jobs"
nice -n 10 cmake --build "$build_dir" -j "$jobs"
t1=$(date +%s)

filter=()
if [ -n "${SKEIN_SANITIZE_TESTS:-}" ]; then filter=(-R "$SKEIN_SANITIZE_TESTS"); fi
if [ -n "$exclude" ]; then filter+=(-E "$exclude"); fi
echo "[sanitize] ctest -L '$labels' ${filter[*]}"
status=0
nice -n 10 ctest --test-dir "$build_dir" -L "$labels" "${filter[@]}" \
  --output-on-failure --timeout "$timeout" -j "$jobs" || status=$?
t2=$(date +%s)

# A report inside a test that still exited 0 (e.g. caught in a forked child) fails the job too.
# Tests marked WILL_FAIL (open fuzz findings, tests/fuzz/CMakeLists.txt) are expected to report.
# (copied first: any ctest call, --show-only too, rewrites LastTest.log)
log="$build_dir/sanitize-tests.log"
if cp "$build_dir/Testing/Temporary/LastTest.log" "$log" 2>/dev/null; then
  reports="$(ctest --test-dir "$build_dir" --show-only=json-v1 | python3 -c '
import json, re, sys
will_fail = {t["name"] for t in json.load(sys.stdin)["tests"]
             if any(p["name"] == "WILL_FAIL" and p["value"] for p in t.get("properties", []))}
name, hits = None, []
pattern = re.compile(r"ERROR: (AddressSanitizer|LeakSanitizer)|runtime error:")
for line in open(sys.argv[1], errors="replace"):
    m = re.match(r"^\d+/\d+ Test: (.+)$", line.rstrip("\n"))
    if m:
        name = m.group(1)
    elif name not in will_fail and pattern.search(line):
        hits.append(f"{name}: {line.rstrip()}")
print("\n".join(hits[:60]))
' "$log")"
  if [ -n "$reports" ]; then
    echo "[sanitize] sanitizer reports in $log:"
    echo "$reports"
    status=1
  fi
fi
echo "[sanitize] build $((t1 - t0)) s, tests $((t2 - t1)) s, total $((t2 - t0)) s"
if [ "$status" -ne 0 ]; then
  echo "[sanitize] FAILED (exit $status)"
  exit 1
fi
echo "[sanitize] clean"
