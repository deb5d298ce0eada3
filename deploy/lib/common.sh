# Shell code shared by deploy/launch.sh, stop.sh, scale.sh, collect.sh and run_local.sh (sourced,
# not run): the hosts file, running deploy/lib/host.sh on a host (directly or over ssh), the
# experiment's recorded layout, finding or building the binaries.
#
# Hosts file: one host per line, '#' starts a comment, blank lines are skipped:
#   ADDRESS [learners | actors | learners,actors] [actors=N] [interface=NAME|ADDR] [ssh=DEST] [dir=PATH]
# ADDRESS is what the DDS peers list holds (the other hosts send to it). learners: this host runs
# solver_learner (and setter_learner when the config has a setter); at most one line says so,
# and when none does the first host runs them. actors / actors=N: this host runs actors, N of
# them or its share of --actors; a line without roles runs actors. interface: transport.interface
# on that host (the config's otherwise). ssh: the ssh destination when it is not ADDRESS (a user,
# a name in ~/.ssh/config); a host is reached over ssh unless it is localhost / 127.0.0.1 / ::1 /
# this machine's name or one of its addresses, without an ssh= of its own. dir: the repository
# on that host (--remote-dir, else the same path as here).

# Repository root of this checkout (deploy/lib/..). A logical path: a symlinked deploy/ keeps
# the folder it was reached through.
SSC_REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)

die() { echo "$SSC_TOOL: $*" >&2; exit 2; }

# parse_hosts FILE ACTORS: fills the H_* arrays, one entry per host, and A_IDS / A_HOST (global
# actor id -> host index). ACTORS is the total for the actor hosts without an actors=N (split as
# evenly as it goes, the first hosts taking the remainder). A bad line exits with FILE:LINE.
parse_hosts() {
  local file=$1 total=$2 n=0 lineno=0 line tok learner_line=0
  H_ADDR=() H_LEARN=() H_ACTS=() H_NACT=() H_IFACE=() H_SSH=() H_DIR=() H_LINE=()
  [[ -r "$file" ]] || die "hosts file '$file' cannot be read"
  while IFS= read -r line || [[ -n "$line" ]]; do
    lineno=$((lineno + 1))
    line=${line%%#*}
    read -ra toks <<<"$line"
    [[ ${#toks[@]} -eq 0 ]] && continue
    local addr=${toks[0]} learn=0 acts=0 nact=-1 iface="" sshd="" dir="" roles=0
    local where="$file:$lineno"
    [[ "$addr" =~ ^[A-Za-z0-9._:-]+$ && "$addr" != *=* ]] || die "$where: '$addr' is not a host address"
    for tok in "${toks[@]:1}"; do
      case "$tok" in
        learners) learn=1; roles=1 ;;
        actors) acts=1; roles=1 ;;
        learners,actors|actors,learners) learn=1; acts=1; roles=1 ;;
        actors=*)
          nact=${tok#actors=}
          [[ "$nact" =~ ^[0-9]+$ && "$nact" -le 64 ]] || die "$where: actors=N needs N in 0..64, got '$nact'"
          acts=1; roles=1 ;;
        interface=?*) iface=${tok#interface=} ;;
        ssh=?*) sshd=${tok#ssh=} ;;
        dir=/*) dir=${tok#dir=} ;;
        dir=*) die "$where: dir= needs an absolute path, got '${tok#dir=}'" ;;
        *) die "$where: unknown field '$tok' (roles learners / actors, actors=N, interface=, ssh=, dir=)" ;;
      esac
    done
    [[ $roles -eq 0 ]] && acts=1
    local i
    for ((i = 0; i < n; i++)); do
      [[ "${H_ADDR[$i]}" == "$addr" ]] && die "$where: host '$addr' is listed twice (first on line ${H_LINE[$i]})"
    done
    if [[ $learn -eq 1 ]]; then
      [[ $learner_line -ne 0 ]] && die "$where: a second learners host (the first is on line $learner_line)"
      learner_line=$lineno
    fi
    H_ADDR+=("$addr") H_LEARN+=("$learn") H_ACTS+=("$acts") H_NACT+=("$nact") H_IFACE+=("$iface")
    H_SSH+=("$sshd") H_DIR+=("$dir") H_LINE+=("$lineno")
    n=$((n + 1))
  done <"$file"
  [[ $n -ge 1 ]] || die "$file: lists no hosts"
  if [[ $learner_line -eq 0 ]]; then H_LEARN[0]=1; fi
  assign_actors "$total" "$file"
}

# One host, this machine: what launch.sh does without --hosts.
local_hosts() {
  H_ADDR=(localhost) H_LEARN=(1) H_ACTS=(1) H_NACT=(-1) H_IFACE=("") H_SSH=("") H_DIR=("") H_LINE=(0)
  assign_actors "$1" ""
}

assign_actors() {  # assign_actors TOTAL FILE: actor ids 0.. over the hosts, in file order
  local total=$1 file=$2 i shared=0 k=0 id=0 c
  for i in "${!H_ADDR[@]}"; do
    [[ ${H_ACTS[$i]} -eq 1 && ${H_NACT[$i]} -lt 0 ]] && shared=$((shared + 1))
  done
  A_IDS=() A_HOST=()
  for i in "${!H_ADDR[@]}"; do
    local count=${H_NACT[$i]}
    if [[ ${H_ACTS[$i]} -eq 0 ]]; then
      count=0
    elif [[ $count -lt 0 ]]; then
      count=$((total / shared))
      [[ $k -lt $((total % shared)) ]] && count=$((count + 1))
      k=$((k + 1))
    fi
    H_NACT[$i]=$count
    for ((c = 0; c < count; c++)); do A_IDS+=("$id") A_HOST+=("$i"); id=$((id + 1)); done
  done
  [[ ${#A_IDS[@]} -ge 1 ]] || die "${file:-localhost}: no actors to run (give --actors N or actors=N on a host)"
}

# A host is run directly when it is this machine, by name or by one of its addresses (hosts
# files usually list addresses: the learners' host is where launch.sh runs), and has no ssh= of
# its own.
is_local() {
  local i=$1 a=${H_ADDR[$1]}
  [[ -n "${H_SSH[$i]}" ]] && return 1
  [[ "$a" == localhost || "$a" == 127.0.0.1 || "$a" == ::1 || "$a" == "$(hostname)" || "$a" == "$(hostname -f 2>/dev/null)" ]] \
    && return 0
  [[ -n "${SSC_OWN_ADDRS:-}" ]] || SSC_OWN_ADDRS=" $(own_addrs | tr '\n' ' ') "
  [[ "$SSC_OWN_ADDRS" == *" $a "* ]]
}

own_addrs() {  # every address of this machine's interfaces, one a line
  ip -o addr show 2>/dev/null | awk '{ sub(/\/.*/, "", $4); print $4 }' || hostname -I 2>/dev/null | tr ' ' '\n'
}

host_dir() {  # the repository on host I
  local i=$1
  if is_local "$i"; then echo "$SSC_REPO"; else echo "${H_DIR[$i]:-${SSC_REMOTE_DIR:-$SSC_REPO}}"; fi
}

# on_host I ARGS...: deploy/lib/host.sh ARGS on host I, in its repository folder; stdin is passed
# on (host.sh untar reads it). ssh: $SSC_SSH (default "ssh"; e.g. "ssh -i KEY -p 2222 -o
# StrictHostKeyChecking=accept-new") with BatchMode, so a missing key fails instead of prompting.
on_host() {
  local i=$1
  shift
  local dir
  dir=$(host_dir "$i")
  if is_local "$i"; then
    (cd "$dir" && deploy/lib/host.sh "$@")
  else
    local -a ssh_cmd
    read -ra ssh_cmd <<<"${SSC_SSH:-ssh}"
    local remote
    remote="cd $(printf '%q' "$dir") && deploy/lib/host.sh$(printf ' %q' "$@")"
    "${ssh_cmd[@]}" -o BatchMode=yes "${H_SSH[$i]:-${H_ADDR[$i]}}" "$remote"
  fi
}

host_label() {  # how the messages name host I
  local i=$1
  if is_local "$i"; then echo "${H_ADDR[$i]} (this machine)"; else echo "${H_ADDR[$i]} (ssh ${H_SSH[$i]:-${H_ADDR[$i]}})"; fi
}

# host_sets I: the --set arguments host I's processes get on top of the config, NUL-separated:
# the launch's, the peers (with a hosts file), the host's interface, its DDS Security folder.
host_sets() {
  local i=$1
  printf '%s\0' "${S_SETS[@]}"
  if [[ $S_PEERS -eq 1 ]]; then printf '%s\0' --set "transport.hosts_file=$S_RUN_DIR/launch/peers"; fi
  if [[ -n "${H_IFACE[$i]}" ]]; then printf '%s\0' --set "transport.interface=${H_IFACE[$i]}"; fi
  if [[ $S_SECURE -eq 1 ]]; then printf '%s\0' --set "transport.security_dir=$S_RUN_DIR/security/hosts/${H_ADDR[$i]}"; fi
}

# The recorded layout of a launched experiment: RUN_DIR/launch/state (bash declarations).
save_state() {
  local f=$1
  {
    # -g: find_run sources this inside a function
    declare -p H_ADDR H_LEARN H_ACTS H_NACT H_IFACE H_SSH H_DIR H_LINE A_IDS A_HOST \
      S_NAME S_RUN_DIR S_CONFIG S_REMOTE_CONFIG S_BIN S_SETS S_WITH_SETTER S_GRACE S_PEERS S_SECURE | sed -e 's/^declare -- /declare -g /' -e 's/^declare -\([a-zA-Z]*\) /declare -g\1 /'
    echo "SSC_REMOTE_DIR=$(printf '%q' "${SSC_REMOTE_DIR:-}")"
  } >"$f.tmp" && mv "$f.tmp" "$f"
}

# find_run NAME|RUN_DIR: sets S_STATE to the experiment's state file and sources it.
find_run() {
  local arg=$1 d
  if [[ -f "$arg/launch/state" ]]; then
    d=$arg
  elif [[ -f "$SSC_REPO/runs/$arg/launch/state" ]]; then
    d=$SSC_REPO/runs/$arg
  else
    die "no launched experiment '$arg' (looked for $arg/launch/state and runs/$arg/launch/state; give the run folder when experiment.run_root is not runs)"
  fi
  S_STATE=$d/launch/state
  # shellcheck disable=SC1090
  source "$S_STATE"
  S_LOCAL_RUN_DIR=$d
}

# find_bin DIR: the binaries' folder, echoed; with no DIR and no build, installs the dependencies
# and builds the release preset first (one status line each, their output in build/setup.log).
find_bin() {
  local bin=$1 d
  if [[ -z "$bin" ]]; then
    for d in build/release/bin build/ci/bin; do [[ -x "$SSC_REPO/$d/solver_learner" ]] && { bin=$d; break; }; done
  fi
  if [[ -z "$bin" ]]; then
    (cd "$SSC_REPO" && build_release >&2) || exit 1
    bin=build/release/bin
  fi
  echo "$bin"
}

build_release() {
  mkdir -p build
  local setup_log=$PWD/build/setup.log
  : >"$setup_log"
  step() {  # step MESSAGE COMMAND...: one status line; the command's output goes to $setup_log
    local message=$1 t0=$SECONDS
    shift
    printf '%s: %s... ' "$SSC_TOOL" "$message"
    echo "=== $message: $*" >>"$setup_log"
    if "$@" >>"$setup_log" 2>&1; then
      echo "done ($((SECONDS - t0)) s)"
    else
      echo "failed"
      echo "$SSC_TOOL: the last lines of $setup_log:"
      tail -n 25 "$setup_log"
      echo "$SSC_TOOL: '$message' failed; the full output is in $setup_log"
      return 1
    fi
  }
  echo "$SSC_TOOL: no build found, setting up (output in $setup_log)"
  step "installing dependencies" deploy/install_deps.sh || return 1
  step "configuring release" cmake --preset release || return 1
  step "building release" cmake --build --preset release --target solver_learner setter_learner actor dds_probe \
    plot_metrics plot_curriculum || return 1
}

# stop_hosts GRACE [PROC...]: host.sh stop on every host at once (every process of the
# experiment when no PROC is named), waiting for all; fails when a host did not answer.
stop_hosts() {
  local grace=$1 i
  shift
  local -a jobs=()
  for i in "${!H_ADDR[@]}"; do
    on_host "$i" stop "$S_RUN_DIR" "${H_ADDR[$i]}" "$grace" "$@" </dev/null 2>&1 | sed "s|^|  ${H_ADDR[$i]}: |" &
    jobs+=($!)
  done
  local j failed=0
  for j in "${jobs[@]}"; do wait "$j" || failed=1; done
  [[ $failed -eq 0 ]] || echo "$SSC_TOOL: a host did not answer (above); its processes may still run: deploy/stop.sh again" >&2
  return $failed
}
