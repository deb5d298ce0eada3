#!/usr/bin/env bash
# Installs the Debian packages this project needs. Idempotent and non-interactive; runs as
# root or through sudo; runs `apt-get update` only when a package is missing.
#   deploy/install_deps.sh          build + test dependencies
#   deploy/install_deps.sh --bench  also the benchmark baselines (PyTorch with OpenBLAS)
#   deploy/install_deps.sh --fuzz   also clang and libFuzzer for tests/bench/fuzz (options combine)
set -euo pipefail

packages=(
  build-essential          # g++ and make
  cmake                    # >= 3.25, the build
  ninja-build              # the presets' generator
  libeigen3-dev            # tensors and GEMM for common/nn
  cyclonedds-dev           # DDS transport (C API, idlc)
  cyclonedds-tools         # ddsperf: the transport benchmark's baseline
  libopencv-dev            # image resize, PNG output and drawing of plots (core, imgproc, imgcodecs)
  libgtest-dev             # unit and integration tests
  libyaml-cpp-dev          # experiment configs are YAML (common/base/config.cc)
  libfmt-dev               # log formatting (std::format is not in g++ 12)
  nlohmann-json3-dev       # JSON: metrics lines, counters, benchmark output, the plot tool's reader
  libcli11-dev             # command-line flags of every process (common/base/flags.cc)
  libgif-dev               # animated GIFs of the env viewer (env/tools/gif_writer.cc)
  python3                  # plotting/bench helper scripts, the solver system test
  python3-scipy            # Student t quantiles of the curriculum bench's 95% intervals (and its unit test)
  python3-yaml             # deploy/reproduce.sh composes a study condition's config over the one it extends
  iproute2                 # network namespaces of the multi-host tests (tests/integration/multihost)
  openssh-server           # the private sshd of the launcher ssh test and one per namespace in the multi-host tests (never started as a service)
  openssh-client           # ssh / deploy/launch.sh, stop.sh, scale.sh, collect.sh reach other hosts over ssh; ssh-keygen of the tests
  openssl                  # deploy/security.sh: the experiment CA, certificates, signed DDS Security documents
  libosmesa6-dev           # off-screen rendering of the 3D room (env/room3d/render: OSMesa on llvmpipe)
  libbullet-dev            # physics of the 3D room (env/room3d: its double-precision build, *-float64)
)
for opt in "$@"; do
  case "$opt" in
    --bench)
      packages+=(
        python3-torch          # the PyTorch CPU baseline of tests/bench/nn
        libopenblas0-pthread   # without it Debian's PyTorch uses the slow reference BLAS
        python3-numpy          # needed by the PyTorch baseline script
      ) ;;
    --fuzz)
      packages+=(
        clang-14               # the fuzz preset's compiler (libFuzzer needs clang's instrumentation)
        libclang-rt-14-dev     # libFuzzer's runtime (libclang_rt.fuzzer) and ASan/UBSan for clang
      ) ;;
    *) echo "install_deps: unknown option $opt (--bench, --fuzz)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install_deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
# Update the package lists only if they are absent or older than a day.
if [[ -z "$(find /var/lib/apt/lists -maxdepth 1 -name '*Packages*' -mtime -1 2>/dev/null | head -n 1)" ]]; then
  $SUDO apt-get update -qq
fi
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
