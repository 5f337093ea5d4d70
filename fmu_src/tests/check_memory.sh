#!/usr/bin/env bash
# Memory and undefined-behaviour check of the FMUs: the controller's and the plant's
# (UETrajectory, Localizer, RISChannel; docs/reliability.md).
#
#   fmu_src/tests/check_memory.sh [work folder]      (default: a new temporary folder)
#
# 1. builds fmu_src twice: plain (the CMake defaults) and with
#    -fsanitize=address,undefined -fno-sanitize-recover=all;
# 2. AddressSanitizer + UndefinedBehaviorSanitizer + LeakSanitizer: the C harness on both FMI
#    versions (normal run, FMU states, bad inputs, a foreign and a freed instance handed back
#    through quarantining memory callbacks, random calls; also the imm and adaptive modes), the
#    10^7-step Kalman soak; then a representative fmpy-driven pytest subset against the
#    sanitizer FMUs, with libasan preloaded into Python (the LUT-format vectors included; the
#    FMI 3 double-free test, a real use after free, skips itself there), and the plant FMUs'
#    own tests (tests/plant/test_*_fmu.py: bad inputs, bad tables, FMU states);
# 3. valgrind memcheck: the harness on the plain build (every leak kind is an error), and a short
#    fmpy-driven run of every FMU (cosim-like steps with bad inputs and FMU states).
#
# Exits non-zero on any sanitizer error, any leak or valgrind error in the harness, and any leak
# or error in the Python runs that comes from the FMU. In the Python runs the host itself
# (CPython, numpy, lxml, ...) leaks at exit; those records are ignored, never a record whose
# first frame outside libc, the sanitizer / valgrind runtime and the host's call-back machinery
# is in one of the FMUs' libraries (lsan_python.supp drops CPython's allocators to keep the log
# short).
# FMI 2 allocations go through the importer's callbacks: tests/fmu/conftest.py counts them and
# every test fails if the FMU does not give back all it got. Needs cmake, a C compiler with
# libasan / libubsan, valgrind, and a Python with the project's test dependencies (python on
# PATH; run from anywhere).
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
work="${1:-$(mktemp -d -t ris-memcheck.XXXXXX)}"
mkdir -p "$work"
python="${PYTHON:-python}"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
sanitize="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1"
failed=0

say() { printf '\n== %s\n' "$*"; }
fail() { printf 'check_memory: FAILED: %s\n' "$*" >&2; failed=1; }

say "building plain and sanitizer variants in $work"
cmake -S "$root/fmu_src" -B "$work/plain" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DRIS_FMU_BUILD_TESTS=ON >/dev/null
cmake --build "$work/plain" >/dev/null
cmake -S "$root/fmu_src" -B "$work/asan" "${generator[@]}" -DCMAKE_BUILD_TYPE=Debug \
    -DRIS_FMU_BUILD_TESTS=ON "-DCMAKE_C_FLAGS=$sanitize" >/dev/null
cmake --build "$work/asan" >/dev/null
for variant in plain asan; do
    for version in 2 3; do
        rm -rf "$work/$variant/x$version"
        "$python" -c "import sys, zipfile; zipfile.ZipFile(sys.argv[1]).extractall(sys.argv[2])" \
            "$work/$variant/RISController_fmi$version.fmu" "$work/$variant/x$version"
    done
done

export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
say "harness under AddressSanitizer + UndefinedBehaviorSanitizer + LeakSanitizer"
for version in 2 3; do
    if ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:strict_string_checks=1" \
        "$work/asan/fmu_harness" "$version" "$work/asan/x$version" 2000 3 20000; then
        echo "FMI $version: no sanitizer error, no leak"
    else
        fail "harness FMI $version under the sanitizers"
    fi
done

for mode in 6 7; do          # the Kalman modes with the largest state: imm, adaptive
    if ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:strict_string_checks=1" \
        "$work/asan/fmu_harness" 3 "$work/asan/x3" 2000 "$mode" 2000 >/dev/null; then
        echo "FMI 3, mode $mode: no sanitizer error, no leak"
    else
        fail "harness FMI 3 mode $mode under the sanitizers"
    fi
done

say "Kalman soak (10^7 steps per mode and noise level) under ASan + UBSan"
if ASAN_OPTIONS="detect_leaks=1:halt_on_error=1" "$work/asan/kalman_soak" 10000000 | tail -1; then
    echo "kalman_soak: no sanitizer error, every covariance symmetric and positive definite"
else
    fail "kalman_soak under the sanitizers"
fi

# first frame outside libc and the runtimes in RISController.so -> our record
ours_in_lsan_log() {
    awk '
        /^(Direct|Indirect) leak/ { inside = 1; decided = 0; next }
        inside && /^ *#[0-9]+ / {
            if (decided) next
            if ($0 ~ /libsanitizer|libasan|libc\.so|libc-|\/libc\/|libffi|_ctypes|libpython/) next
            decided = 1
            if ($0 ~ /RISController|RISChannel|Localizer|UETrajectory|Scheduler|fmu_src\//) {
                ours++; print
            }
            next
        }
        inside && /^$/ { inside = 0 }
        END { exit ours > 0 ? 0 : 1 }
    ' "$@"
}

say "fmpy-driven pytest subset against the sanitizer FMUs (libasan preloaded)"
rm -f "$work"/lsan.*
if ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:log_path=$work/lsan" \
    LSAN_OPTIONS="exitcode=0:suppressions=$here/lsan_python.supp:print_suppressions=0" \
    LD_PRELOAD="$(cc -print-file-name=libasan.so)" RIS_FMU_DIR="$work/asan" \
    RIS_FUZZ_STEPS="${RIS_FUZZ_STEPS:-2000}" PYTHONPATH="$root" \
    "$python" -m pytest -q -p no:cacheprovider --rootdir "$root" \
        "$root/tests/fmu/test_fmu_reliability.py" "$root/tests/fmu/test_fmu_behaviour.py" \
        "$root/tests/fmu/test_fmu_properties.py" "$root/tests/fmu/test_fmu_vectors.py" \
        "$root/tests/fmu/test_fmu_lut_files.py" "$root/tests/fmu/test_fmu_tdma.py" \
        "$root/tests/fmu/test_fmu_kalman.py::test_fmu_state_carries_the_whole_filter" \
        "$root/tests/fmu/test_fmu_equivalence.py::test_other_geometry_and_parameters" \
        "$root/tests/fmu/test_fmu_equivalence.py::test_start_time_and_uneven_steps" \
        "$root/tests/plant/test_channel_fmu.py" "$root/tests/plant/test_localizer_fmu.py" \
        "$root/tests/plant/test_trajectory_fmu.py" "$root/tests/plant/test_scheduler_fmu.py"; then
    echo "pytest subset passed (an ASan / UBSan error would have aborted it)"
else
    fail "pytest subset under the sanitizers"
fi
if ls "$work"/lsan.* >/dev/null 2>&1 \
        && grep -q "ERROR: AddressSanitizer\|runtime error:" "$work"/lsan.*; then
    fail "sanitizer errors in $work/lsan.*"
fi
if ls "$work"/lsan.* >/dev/null 2>&1 && ours_in_lsan_log "$work"/lsan.*; then
    fail "leaks from the FMU in the Python run (records above, logs in $work/lsan.*)"
else
    echo "no leak record from the FMU ($(cat "$work"/lsan.* 2>/dev/null \
        | grep -c '^\(Direct\|Indirect\) leak' || true) host records ignored)"
fi

say "harness under valgrind memcheck (plain build)"
for version in 2 3; do
    if valgrind -q --leak-check=full --show-leak-kinds=all --errors-for-leak-kinds=all \
        --error-exitcode=9 "$work/plain/fmu_harness" "$version" "$work/plain/x$version" 200 3 \
        2000; then
        echo "FMI $version: 0 valgrind errors, 0 leaks"
    else
        fail "harness FMI $version under valgrind"
    fi
done

say "fmpy-driven run under valgrind memcheck (plain build)"
rm -rf "$work"/plain/*.valgrind
PYTHONMALLOC=malloc valgrind --leak-check=full --show-leak-kinds=definite,indirect \
    --num-callers=40 --keep-debuginfo=yes \
    --xml=yes --xml-file="$work/valgrind-python.xml" \
    "$python" "$here/valgrind_run.py" \
    "$work"/plain/{RISController,UETrajectory,Localizer,RISChannel,Scheduler}_fmi{2,3}.fmu \
    || fail "the fmpy-driven run under valgrind"
if ! "$python" "$here/valgrind_run.py" --report "$work/valgrind-python.xml"; then
    fail "valgrind errors or leaks from the FMU in the fmpy-driven run"
fi

if [ "$failed" -ne 0 ]; then
    echo "check_memory: FAILED (logs in $work)" >&2
    exit 1
fi
echo "check_memory: all clean (logs in $work)"
