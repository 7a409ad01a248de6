#!/usr/bin/env bash
# Build the human body model.
#
#   1. Installs the Debian packages listed in build_fmu/packages.txt that are
#      missing (as root; otherwise prints the apt-get line and stops), and the
#      npm package the tests use (the glTF validator, in ~/.cache/hbm/npm).
#   2. Builds the FMU's win64 binary (build_fmu/win64/build.sh: mingw-w64; the dependencies
#      once per machine, outside the clone), unless --no-win64, --sanitize or no mingw-w64.
#      Configures a CMake build (Release in <repo>/build by default).
#   3. Builds it with all cores.
#   4. Packages the FMU (<build dir>/HumanBody.fmu).
#   5. Runs the default load case (validation/cases/nbdl_15g_frontal.json) through it with
#      `hbm run` and prints its summary (not in a --sanitize build).
#
# Re-running is incremental: the build directory is never wiped.
# Run with --help for the options.
set -euo pipefail

# ---------------------------------------------------------------------------
# Locations (independent of the caller's current directory)
# ---------------------------------------------------------------------------
SCRIPT_DIR="$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)"
REPO_ROOT="$(cd -- "${SCRIPT_DIR}/.." && pwd)"
PACKAGES_FILE="${SCRIPT_DIR}/packages.txt"
PROG="$(basename -- "$0")"

# ---------------------------------------------------------------------------
# Defaults (may be changed by the options)
# ---------------------------------------------------------------------------
INSTALL_PACKAGES=1   # --no-install sets 0
WIN64=1              # --no-win64 sets 0
SANITIZE=0           # --sanitize sets 1
BUILD_DIR=""         # --build-dir; default depends on --sanitize
BUILD_TYPE=""        # --type; default depends on --sanitize
JOBS="$(nproc 2>/dev/null || echo 2)"
EXTRA_CMAKE_ARGS=()  # everything after '--'

usage() {
  cat <<EOF
Usage: ${PROG} [options] [-- extra cmake configure arguments]

Installs missing Debian packages, configures and builds the project.

Options:
  --no-install        Skip the Debian package check/installation step.
  --no-win64          Build the linux64 binary only (no build_fmu/win64/build.sh step).
  --build-dir DIR     Build directory (default: <repo>/build, or <repo>/build-asan
                      with --sanitize). A relative DIR is taken relative to the
                      current directory.
  --type TYPE         CMake build type: Debug, Release or RelWithDebInfo
                      (default: Release, or RelWithDebInfo with --sanitize).
  --sanitize          AddressSanitizer + UndefinedBehaviorSanitizer build
                      (-DHBM_SANITIZE=ON -DHBM_BUILD_BENCHMARKS=OFF).
  -j, --jobs N        Parallel build jobs (default: number of cores, ${JOBS}).
  -h, --help          Show this help and exit.

Arguments after '--' are passed to the CMake configure step, e.g.
  ${PROG} -- -DHBM_WITH_MUJOCO=OFF
EOF
}

die() {
  echo "${PROG}: error: $*" >&2
  exit 1
}

log() {
  echo "==> $*"
}

# ---------------------------------------------------------------------------
# Argument parsing
# ---------------------------------------------------------------------------
parse_args() {
  while [[ $# -gt 0 ]]; do
    case "$1" in
      --no-install) INSTALL_PACKAGES=0 ;;
      --no-win64) WIN64=0 ;;
      --sanitize) SANITIZE=1 ;;
      --build-dir)
        [[ $# -ge 2 && -n "$2" ]] || die "--build-dir needs a directory"
        BUILD_DIR="$2"
        shift
        ;;
      --build-dir=*) BUILD_DIR="${1#*=}" ;;
      --type)
        [[ $# -ge 2 ]] || die "--type needs a value (Debug|Release|RelWithDebInfo)"
        BUILD_TYPE="$2"
        shift
        ;;
      --type=*) BUILD_TYPE="${1#*=}" ;;
      -j | --jobs)
        [[ $# -ge 2 ]] || die "$1 needs a number"
        JOBS="$2"
        shift
        ;;
      --jobs=*) JOBS="${1#*=}" ;;
      -h | --help)
        usage
        exit 0
        ;;
      --)
        shift
        EXTRA_CMAKE_ARGS=("$@")
        break
        ;;
      *)
        echo "${PROG}: error: unknown argument: $1" >&2
        usage >&2
        exit 2
        ;;
    esac
    shift
  done

  # Defaults that depend on --sanitize.
  if [[ ${SANITIZE} -eq 1 ]]; then
    : "${BUILD_DIR:=${REPO_ROOT}/build-asan}"
    : "${BUILD_TYPE:=RelWithDebInfo}"
  else
    : "${BUILD_DIR:=${REPO_ROOT}/build}"
    : "${BUILD_TYPE:=Release}"
  fi

  case "${BUILD_TYPE}" in
    Debug | Release | RelWithDebInfo) ;;
    *) die "invalid --type '${BUILD_TYPE}' (expected Debug, Release or RelWithDebInfo)" ;;
  esac
  [[ "${JOBS}" =~ ^[1-9][0-9]*$ ]] || die "invalid job count '${JOBS}'"

  # Make the build directory absolute (relative to the caller's directory).
  if [[ "${BUILD_DIR}" != /* ]]; then
    BUILD_DIR="${PWD}/${BUILD_DIR}"
  fi
}

# ---------------------------------------------------------------------------
# Step 1: Debian packages
# ---------------------------------------------------------------------------

# Print the package names of packages.txt, one per line (comments stripped).
required_packages() {
  sed -e 's/#.*//' -e 's/[[:space:]]//g' -e '/^$/d' "${PACKAGES_FILE}"
}

# True if the Debian package $1 is installed.
package_installed() {
  local status
  status="$(dpkg-query -W -f='${Status}' "$1" 2>/dev/null)" || return 1
  [[ "${status}" == "install ok installed" ]]
}

install_packages() {
  if ! command -v dpkg-query >/dev/null 2>&1; then
    echo "${PROG}: warning: dpkg-query not found (not Debian?); skipping the package step" >&2
    return 0
  fi
  [[ -r "${PACKAGES_FILE}" ]] || die "cannot read ${PACKAGES_FILE}"

  local pkg
  local -a missing=()
  while IFS= read -r pkg; do
    package_installed "${pkg}" || missing+=("${pkg}")
  done < <(required_packages)

  if [[ ${#missing[@]} -eq 0 ]]; then
    log "All required Debian packages are installed"
    return 0
  fi

  local install_cmd="apt-get install -y --no-install-recommends ${missing[*]}"
  if [[ "$(id -u)" -ne 0 ]]; then
    {
      echo "${PROG}: missing Debian packages: ${missing[*]}"
      echo "${PROG}: not root, so not installing them. Install them as root (after apt-get update):"
      echo "${install_cmd}"
      echo "e.g. sudo apt-get update && sudo ${install_cmd}"
      echo "${PROG}: then run this script again (or pass --no-install to skip this check)."
    } >&2
    exit 1
  fi

  log "Installing missing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  # Wait for a concurrent apt/dpkg (e.g. unattended-upgrades) instead of failing.
  local -a apt_opts=(-o DPkg::Lock::Timeout=600)
  apt-get -q "${apt_opts[@]}" update
  apt-get -q "${apt_opts[@]}" install -y --no-install-recommends "${missing[@]}"
}

# The npm tools the tests use: the Khronos glTF validator (npm package gltf-validator, a pinned
# version), installed once per machine outside the clone, in ~/.cache/hbm/npm (HBM_NPM_PREFIX
# overrides it). node comes from the Debian package nodejs; npm, if no npm is on the PATH, from
# the Debian package npm.
GLTF_VALIDATOR_VERSION="2.0.0-dev.3.10"
NPM_PREFIX="${HBM_NPM_PREFIX:-${HOME}/.cache/hbm/npm}"
install_npm_tools() {
  local pkg="${NPM_PREFIX}/node_modules/gltf-validator/package.json"
  if [[ -f "${pkg}" ]] && grep -q "\"version\": \"${GLTF_VALIDATOR_VERSION}\"" "${pkg}"; then
    log "The glTF validator ${GLTF_VALIDATOR_VERSION} is installed (${NPM_PREFIX})"
    return 0
  fi
  if ! command -v npm >/dev/null 2>&1; then
    [[ "$(id -u)" -eq 0 ]] || die "npm is missing: install the Debian package npm as root (apt-get install npm), then run this script again"
    log "Installing the Debian package npm"
    DEBIAN_FRONTEND=noninteractive apt-get -q -o DPkg::Lock::Timeout=600 install -y --no-install-recommends npm
  fi
  log "Installing the glTF validator ${GLTF_VALIDATOR_VERSION} (npm) in ${NPM_PREFIX}"
  mkdir -p "${NPM_PREFIX}"
  npm install --prefix "${NPM_PREFIX}" --no-audit --no-fund --loglevel=error \
    "gltf-validator@${GLTF_VALIDATOR_VERSION}" \
    || die "npm could not install gltf-validator@${GLTF_VALIDATOR_VERSION} (is the npm registry reachable?)"
}

# The FMU's win64 binary (build_fmu/win64/build.sh: the dependencies built once per machine,
# then HumanBody.dll in <repo>/build-win64), which the linux64 build packages beside its own.
# Not for a --sanitize build (its FMU is for the sanitizers' tests only) nor with --no-win64; a
# machine without mingw-w64 builds linux64 only and says so.
WIN64_ARGS=()
build_win64() {
  if [[ ${SANITIZE} -eq 1 || ${WIN64} -eq 0 ]]; then
    WIN64_ARGS=(-DHBM_WIN64_BUILD_DIR=)
    return 0
  fi
  local rc=0
  "${SCRIPT_DIR}/win64/build.sh" --jobs "${JOBS}" || rc=$?
  if [[ ${rc} -eq 3 ]]; then
    log "No mingw-w64 here: the FMU carries binaries/linux64 only (no binaries/win64)"
    WIN64_ARGS=(-DHBM_WIN64_BUILD_DIR=)
    return 0
  fi
  [[ ${rc} -eq 0 ]] || die "the win64 build failed (build_fmu/win64/build.sh, exit ${rc})"
  WIN64_ARGS=(-DHBM_WIN64_BUILD_DIR="${REPO_ROOT}/build-win64")
}

# ---------------------------------------------------------------------------
# Step 2 and 3: configure and build
# ---------------------------------------------------------------------------
configure() {
  local -a args=(
    -S "${REPO_ROOT}"
    -B "${BUILD_DIR}"
    -DCMAKE_BUILD_TYPE="${BUILD_TYPE}"
  )
  # Every project option is set explicitly, so a build directory left
  # configured otherwise (by hand) gets the same configuration as CI.
  # Arguments after '--' come last and so override these.
  if [[ ${SANITIZE} -eq 1 ]]; then
    args+=(-DHBM_SANITIZE=ON -DHBM_BUILD_BENCHMARKS=OFF)
  else
    args+=(-DHBM_SANITIZE=OFF -DHBM_BUILD_BENCHMARKS=ON)
  fi
  # The compiler cache when installed (its cache outside the clone, ccache's own default).
  if command -v ccache >/dev/null 2>&1; then
    args+=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  else
    args+=(-DCMAKE_C_COMPILER_LAUNCHER= -DCMAKE_CXX_COMPILER_LAUNCHER=)
  fi
  args+=(-DHBM_WITH_MUJOCO=ON -DHBM_GLTF_VALIDATOR="${NPM_PREFIX}/node_modules/gltf-validator"
    "${WIN64_ARGS[@]}" "${EXTRA_CMAKE_ARGS[@]}")

  log "Configuring ${BUILD_TYPE} build in ${BUILD_DIR}$([[ ${SANITIZE} -eq 1 ]] && echo ' (ASan+UBSan)')"
  cmake "${args[@]}"
}

build() {
  log "Building with ${JOBS} parallel jobs"
  # ccache: paths below the clone hashed relative to it, and the working directory not hashed
  # (ccache hashes it for builds with debug information, the sanitizer build's), so that another
  # clone's objects match.
  CCACHE_BASEDIR="${REPO_ROOT}" CCACHE_NOHASHDIR=true cmake --build "${BUILD_DIR}" --parallel "${JOBS}"
}

# ---------------------------------------------------------------------------
# Step 4: FMU packaging.
# ---------------------------------------------------------------------------
# The CMake target HumanBody_fmu (part of ALL, so normally already built by
# step 3) zips ${BUILD_DIR}/HumanBody.fmu: modelDescription.xml generated from
# the variable table, binaries/linux64/HumanBody.so, resources/ and
# documentation/index.html.
package_fmu() {
  log "Packaging the FMU"
  cmake --build "${BUILD_DIR}" --parallel "${JOBS}" --target HumanBody_fmu
  [[ -f "${BUILD_DIR}/HumanBody.fmu" ]] || die "packaging did not produce ${BUILD_DIR}/HumanBody.fmu"
  log "FMU: ${BUILD_DIR}/HumanBody.fmu"
}

# ---------------------------------------------------------------------------
# Step 5: the default load case through the packaged FMU.
# ---------------------------------------------------------------------------
run_default_case() {
  [[ ${SANITIZE} -eq 1 ]] && return 0
  local case_file="${REPO_ROOT}/validation/cases/nbdl_15g_frontal.json"
  local out="${BUILD_DIR}/runs/nbdl_15g_frontal"
  log "Running the default load case: ${case_file}"
  "${BUILD_DIR}/bin/hbm" run "${case_file}" --fmu "${BUILD_DIR}/HumanBody.fmu" --out "${out}" \
    || die "the default load case failed"
}

main() {
  parse_args "$@"
  if [[ ${INSTALL_PACKAGES} -eq 1 ]]; then
    install_packages
    install_npm_tools
  fi
  build_win64
  configure
  build
  package_fmu
  run_default_case
  log "Build finished: ${BUILD_DIR}"
}

main "$@"
