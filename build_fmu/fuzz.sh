#!/usr/bin/env bash
# Build and run the libFuzzer targets (tests/fuzz/, issue 24) with Debian's clang.
#
#   ./build_fmu/fuzz.sh                 smoke run: each target 20 s from its seed corpus
#   ./build_fmu/fuzz.sh --time 10       what CI runs
#   ./build_fmu/fuzz.sh --runs 1000000  the long run: each target to 1e6 executions
#   ./build_fmu/fuzz.sh --time 600      each target for 600 s
#   ./build_fmu/fuzz.sh --only fuzz_state --runs 1000000
#
# The build is in <repo>/build-fuzz (clang, -DHBM_FUZZ=ON: every library instrumented, ASan and
# UBSan on); the corpus grows in <build-fuzz>/corpus/<target>/ from the seeds in
# tests/fuzz/corpus/<target>/ (fuzz_state's seeds are states the target writes itself, since
# a state holds its model's key). A finding (crash, sanitizer report, leak, a trap of the
# target's checks) stops that target with libFuzzer's report and the input in
# <build-fuzz>/findings/; the script then exits non-zero. At the end it prints, per target, the
# executions and the outcome.
set -euo pipefail

SCRIPT_DIR="$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)"
REPO_ROOT="$(cd -- "${SCRIPT_DIR}/.." && pwd)"
BUILD_DIR="${REPO_ROOT}/build-fuzz"
JOBS="$(nproc 2>/dev/null || echo 2)"
TARGETS=(fuzz_state fuzz_load_case fuzz_posture fuzz_model_json)
RUNS=""
TIME=20

usage() {
  sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
}

while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs)
      RUNS="$2"
      TIME=""
      shift
      ;;
    --time)
      TIME="$2"
      RUNS=""
      shift
      ;;
    --only)
      TARGETS=("$2")
      shift
      ;;
    --build-dir)
      BUILD_DIR="$2"
      shift
      ;;
    -h | --help)
      usage
      exit 0
      ;;
    *)
      echo "fuzz.sh: unknown option '$1' (--help lists them)" >&2
      exit 2
      ;;
  esac
  shift
done

if ! command -v clang++ > /dev/null; then
  echo "fuzz.sh: clang++ not found: install the Debian package clang (build_fmu/packages.txt)" >&2
  exit 1
fi

# The compiler cache when installed, as build.sh uses it (outside the clone, paths below the clone
# hashed relative to it and the working directory not hashed, so that another clone's objects
# match although this build has debug information).
LAUNCHER=()
if command -v ccache > /dev/null; then
  LAUNCHER=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="${REPO_ROOT}" CCACHE_NOHASHDIR=true
fi
echo "==> Configuring ${BUILD_DIR} (clang, HBM_FUZZ=ON)"
cmake -S "${REPO_ROOT}" -B "${BUILD_DIR}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DHBM_FUZZ=ON \
  -DHBM_BUILD_BENCHMARKS=OFF -DHBM_WITH_MUJOCO=OFF "${LAUNCHER[@]}" \
  > "${REPO_ROOT}/.fuzz-configure.log" 2>&1 || {
  cat "${REPO_ROOT}/.fuzz-configure.log" >&2
  exit 1
}
mv "${REPO_ROOT}/.fuzz-configure.log" "${BUILD_DIR}/configure.log"
echo "==> Building ${TARGETS[*]}"
cmake --build "${BUILD_DIR}" -j "${JOBS}" --target "${TARGETS[@]}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
mkdir -p "${BUILD_DIR}/findings"
declare -a SUMMARY=()
FAILED=0
for t in "${TARGETS[@]}"; do
  corpus="${BUILD_DIR}/corpus/${t}"
  mkdir -p "${corpus}"
  cp -n "${REPO_ROOT}/tests/fuzz/corpus/${t}/"* "${corpus}/" 2> /dev/null || true
  if [[ "${t}" == fuzz_state ]]; then
    HBM_FUZZ_WRITE_SEEDS="${corpus}" "${BUILD_DIR}/bin/${t}" > "${BUILD_DIR}/${t}.seeds.log" 2>&1 || {
      cat "${BUILD_DIR}/${t}.seeds.log" >&2
      exit 1
    }
  fi
  limit=(-max_total_time="${TIME}")
  [[ -n "${RUNS}" ]] && limit=(-runs="${RUNS}")
  log="${BUILD_DIR}/${t}.log"
  echo "==> ${t} ${limit[*]} (log: ${log})"
  rc=0
  # -rss_limit_mb: the state target holds the model and its data (about 1 GB with ASan).
  "${BUILD_DIR}/bin/${t}" "${limit[@]}" -max_len=400000 -rss_limit_mb=4096 \
    -artifact_prefix="${BUILD_DIR}/findings/${t}-" -print_final_stats=1 "${corpus}" \
    > "${log}" 2>&1 || rc=$?
  execs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "${log}" | grep -o '[0-9]*$' || true)"
  if [[ ${rc} -ne 0 ]]; then
    FAILED=1
    tail -40 "${log}"
    SUMMARY+=("$(printf '%-16s %12s executions  FINDING (exit %d), see %s' "${t}" "${execs:-?}" "${rc}" "${log}")")
  else
    SUMMARY+=("$(printf '%-16s %12s executions  no finding' "${t}" "${execs:-?}")")
  fi
done
echo "==> Fuzzing summary"
printf '%s\n' "${SUMMARY[@]}"
exit ${FAILED}
