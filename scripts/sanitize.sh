#!/usr/bin/env bash
# The whole test suite under ASan + UBSan (build-san, clang, Debug asserts, -O1), then the
# threaded tests under TSan (build-tsan). docs/reliability.md says what runs and why.
#
#   scripts/sanitize.sh                 both runs
#   scripts/sanitize.sh asan | tsan     one of them
#   scripts/sanitize.sh --build-only [TARGET...]   configure build-san, build TARGETs (or all)
#
# JOBS (default: the number of cores) sets the build's and ctest's parallelism. Exits non-zero
# on a build failure, a failed test or a sanitizer report.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD
JOBS=${JOBS:-$(nproc)}

# The sanitizer runtimes' settings, for every process the tests start (the hrisk binary too).
# Leaks are errors; UBSan stops at the first report (-fno-sanitize-recover) with a stack.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$src/scripts/sanitize/lsan.supp:print_suppressions=0}

configure_san() {
  if [ ! -f build-san/build.ninja ]; then
    CC=clang CXX=clang++ cmake -S . -B build-san -G Ninja -DCMAKE_BUILD_TYPE=Debug \
      -DCMAKE_CXX_FLAGS="-O1" -DHRISK_SANITIZE=address,undefined -DHRISK_FUZZ=ON \
      -DHRISK_BUILD_BENCH=OFF -DHRISK_MPI=OFF -DHRISK_PYTHON=OFF > /dev/null
  fi
}

# Both sanitized builds leave out the Python module (HRISK_PYTHON=OFF: an instrumented extension
# needs the sanitizer runtime preloaded into python3, and its tests run in the normal build), and
# hrisk-mpi (HRISK_MPI=OFF): Open MPI's and PETSc's runtimes
# are not instrumented, keep their allocations until exit by design, and start helper
# processes that a sanitizer runtime cannot follow; the distributed tests run in the normal
# build.
# Tests that cannot run in a sanitized build, and why (docs/reliability.md):
#  embedding_example, pkgconfig_prefix: install the package and build a consumer with the
#  system compiler and no -fsanitize, which cannot link the instrumented static libraries;
#  they test packaging and run in the normal build.
#  Writing.CheckResultsOnAFullDiskFailAndKeepTheOldFile fakes a full disk with `ulimit -f 0`:
#  clang's libomp (the sanitizer builds' OpenMP) registers itself in a /dev/shm file at start-up
#  and dies of SIGBUS writing it under that limit, before hrisk runs; the normal build (GCC's
#  libgomp) runs it.
ASAN_EXCLUDE='^(embedding_example|pkgconfig_prefix|Writing\.CheckResultsOnAFullDiskFailAndKeepTheOldFile)$'
# QUICK=1 (CI's per-change stage) also leaves out the slowest tests under ASan, each a
# comparison of the predictor with a slower reference that the normal build runs in full (the
# two first ~4 minutes of one core together, the other three ~2.5):
# Cell.PredictGeneralPathAgreesWithTheFastPath (156 s), Robustness.TenMegabyteFile (90 s),
# PredictorOnAbstraction.EqualsTheGeneralPathForWhatAGoCommitsTo and the two
# InStepTables.PredictionsEqualTheSegmentBySegmentReference* tests; the full run (no QUICK) has
# them.
if [ -n "${QUICK:-}" ]; then
  ASAN_EXCLUDE='^(embedding_example|pkgconfig_prefix|Writing\.CheckResultsOnAFullDiskFailAndKeepTheOldFile|Cell\.PredictGeneralPathAgreesWithTheFastPath|Robustness\.TenMegabyteFile|PredictorOnAbstraction\.EqualsTheGeneralPathForWhatAGoCommitsTo|InStepTables\.PredictionsEqualTheSegmentBySegmentReference.*)$'
fi

run_asan() {
  configure_san
  echo "== build-san (clang, ASan+UBSan, -O1, asserts): build"
  time ninja -C build-san -j"$JOBS"
  echo "== build-san: ctest"
  time ctest --test-dir build-san --output-on-failure -j"$JOBS" -E "$ASAN_EXCLUDE" --timeout 1500
}

# The code that runs on several threads: the bounded iterations (OpenMP, checker/), the .tra
# reader's two threads (models/prism_explicit.cpp), the abstraction build's thread pool
# (abstraction/kernel.cpp), the simulation study's threads (sim/study.cpp). Their tests:
TSAN_TARGETS="checker_test models_test workcell_test abstraction_kernel_test sim_test"
TSAN_TESTS='BoundedUntil\.|^Next\.|ReadByTwoThreads|DeadlocksAnywhere|ReadsAPipe|^Kernel\.|^ParallelFor\.|^Study\.'

run_tsan() {
  if [ ! -f build-tsan/build.ninja ]; then
    CC=clang CXX=clang++ cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=Debug \
      -DCMAKE_CXX_FLAGS="-O1" -DHRISK_SANITIZE=thread -DHRISK_BUILD_BENCH=OFF -DHRISK_MPI=OFF \
      -DHRISK_PYTHON=OFF > /dev/null
  fi
  echo "== build-tsan (clang, TSan, -O1, asserts): build $TSAN_TARGETS"
  time ninja -C build-tsan -j"$JOBS" $TSAN_TARGETS
  echo "== build-tsan: ctest -R '$TSAN_TESTS'"
  # libomp is not built with TSan: its barriers and task queues are invisible to TSan, which
  # then reports the iterations' hand-offs as races. Archer (LLVM's OMPT tool for TSan) tells
  # TSan about OpenMP's synchronisation.
  local archer
  archer=$(ls /usr/lib/llvm-*/lib/libarcher.so 2> /dev/null | tail -n 1 || true)
  time env OMP_TOOL_LIBRARIES="${archer:-}" OMP_NUM_THREADS=2 \
    TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1:suppressions=$src/scripts/sanitize/tsan.supp}" \
    ctest --test-dir build-tsan --output-on-failure -j"$JOBS" -R "$TSAN_TESTS" --timeout 1500
}

case "${1:-all}" in
  --build-only)
    shift
    configure_san
    ninja -C build-san -j"$JOBS" "$@"
    ;;
  asan) run_asan ;;
  tsan) run_tsan ;;
  all)
    run_asan
    run_tsan
    ;;
  *)
    echo "usage: $0 [asan|tsan|all] | --build-only [TARGET...]" >&2
    exit 2
    ;;
esac
