#!/usr/bin/env bash
# Starts an experiment on this machine or on every host of a hosts file: solver_learner,
# setter_learner (when actor.goal_source is setter or goal_gan) and the actors, each under a keeper that
# restarts it when it dies abnormally (a learner from its last checkpoint), their logs, metrics
# and pid files in runs/<name>/ on their host. Prints where everything is; then, unless
# --detach, shows the learners' progress and ends the experiment everywhere when the solver
# learner finishes (learner.max_updates), every actor has (actor.max_frames), or on Ctrl-C.
#
#   deploy/launch.sh CONFIG [--hosts FILE] [--actors N] [--resume] [--set key=value ...]
#                    [--bin DIR] [--remote-dir DIR] [--grace S] [--security auto|on|off] [--detach]
#
# --hosts: the hosts file (format in deploy/lib/common.sh; without it, this machine only).
# --actors: actors on the hosts without an actors=N (default 2). --bin: the binaries' folder on
# every host (default build/release/bin, else build/ci/bin; on this machine, with neither, the
# dependencies are installed and the release preset built first). --remote-dir: the repository
# on the ssh hosts (default: this one's path). --grace: seconds between SIGTERM and SIGKILL when
# stopping (default 20). --security: DDS Security through deploy/security.sh (auto: on for more
# than one host, when that script exists). ssh: $SSC_SSH (default "ssh"), always with BatchMode.
# Then: deploy/stop.sh NAME, deploy/scale.sh NAME +N|-N, deploy/collect.sh NAME.
set -euo pipefail
SSC_TOOL=launch
source "$(dirname "$0")/lib/common.sh"
# CONFIG and --hosts: relative to the current folder, else to the repository.
here=$PWD
cd "$SSC_REPO"
from_here() { if [[ "$1" != /* && -e "$here/$1" && ! -e "$1" ]]; then echo "$here/$1"; else echo "$1"; fi; }

usage() {
  echo "usage: $0 CONFIG [--hosts FILE] [--actors N] [--resume] [--set key=value ...] [--bin DIR] [--remote-dir DIR] [--grace S] [--security auto|on|off] [--detach]" >&2
  exit 2
}
[[ $# -ge 1 ]] || usage
config=$(from_here "$1")
shift
[[ -f "$config" ]] || die "config '$config' not found"
hosts_file="" actors=2 resume=0 bin="" detach=0 grace=20 security=auto
sets=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --hosts) [[ $# -ge 2 ]] || usage; hosts_file=$2; shift 2 ;;
    --hosts=*) hosts_file=${1#--hosts=}; shift ;;
    --actors) [[ $# -ge 2 ]] || usage; actors=$2; shift 2 ;;
    --actors=*) actors=${1#--actors=}; shift ;;
    --resume) resume=1; shift ;;
    --set) [[ $# -ge 2 ]] || usage; sets+=(--set "$2"); shift 2 ;;
    --set=*) sets+=(--set "${1#--set=}"); shift ;;
    --bin) [[ $# -ge 2 ]] || usage; bin=$2; shift 2 ;;
    --bin=*) bin=${1#--bin=}; shift ;;
    --remote-dir) [[ $# -ge 2 ]] || usage; SSC_REMOTE_DIR=$2; shift 2 ;;
    --remote-dir=*) SSC_REMOTE_DIR=${1#--remote-dir=}; shift ;;
    --grace) [[ $# -ge 2 ]] || usage; grace=$2; shift 2 ;;
    --security) [[ $# -ge 2 ]] || usage; security=$2; shift 2 ;;
    --security=*) security=${1#--security=}; shift ;;
    --detach) detach=1; shift ;;
    *) echo "launch: unknown argument '$1'" >&2; usage ;;
  esac
done
[[ "$actors" =~ ^[0-9]+$ && "$actors" -le 64 ]] || die "--actors must be 0..64, got '$actors'"
[[ "$grace" =~ ^[0-9]+$ ]] || die "--grace must be whole seconds, got '$grace'"
if [[ -n "$hosts_file" ]]; then
  hosts_file=$(from_here "$hosts_file")
  parse_hosts "$hosts_file" "$actors"
else
  local_hosts "$actors"
fi
bin=$(find_bin "$bin")
for exe in solver_learner setter_learner actor; do
  [[ -x "$bin/$exe" ]] || die "'$bin/$exe' missing: build first (cmake --preset release && cmake --build --preset release) or give --bin"
done

# experiment.name / experiment.run_root / actor.goal_source of the effective config, asked of a
# process (every process reads the same schema); a bad config or --set fails here, naming it.
exp=$("$bin/solver_learner" --config "$config" "${sets[@]}" --get experiment.name --get experiment.run_root \
  --get actor.goal_source) || exit 2
{ read -r name; read -r root; read -r goal_source; } <<<"$exp"
run_dir=$root/$name
with_setter=0
[[ "$goal_source" == setter || "$goal_source" == goal_gan ]] && with_setter=1
mkdir -p "$run_dir/launch"
nhosts=${#H_ADDR[@]}

# DDS Security (deploy/security.sh: an experiment CA, one identity per host, signed governance
# and permissions): on for a run on several hosts when that script is there (--security auto),
# or as asked. Each host gets its own folder of it and transport.security_dir pointing there.
secure=0
case "$security" in
  on) [[ -x deploy/security.sh ]] || die "--security on: deploy/security.sh is missing"; secure=1 ;;
  auto) [[ -x deploy/security.sh && $nhosts -gt 1 ]] && secure=1 ;;
  off) ;;
  *) die "--security must be auto, on or off, got '$security'" ;;
esac
printf '%s\n' "${H_ADDR[@]}" >"$run_dir/launch/peers"
[[ -n "$hosts_file" ]] && cp "$hosts_file" "$run_dir/launch/hosts"
if [[ $secure -eq 1 ]]; then
  echo "launch: DDS Security on (--security off: plain): deploy/security.sh $name -> $run_dir/security/"
  # Its hints name this machine's copies; each host gets its own folder below instead.
  deploy/security.sh "$name" --hosts "$run_dir/launch/peers" --out "$run_dir/security" 2>&1 \
    | sed -e '/--set transport.security_dir=/d' -e 's/^/  /' || die "deploy/security.sh failed"
fi

# The config each host reads: this one here; a copy in the run folder on the ssh hosts (the
# file may not exist there, or differ), also kept here as the record of what they read.
remote_config=$run_dir/launch/config.yaml
if [[ "$(realpath "$config")" != "$(realpath -m "$remote_config")" ]]; then cp "$config" "$remote_config"; fi
S_NAME=$name S_RUN_DIR=$run_dir S_CONFIG=$config S_REMOTE_CONFIG=$remote_config S_BIN=$bin S_SETS=("${sets[@]}")
S_WITH_SETTER=$with_setter S_GRACE=$grace S_PEERS=0 S_SECURE=$secure
[[ -n "$hosts_file" ]] && S_PEERS=1
save_state "$run_dir/launch/state"

echo "launch: experiment '$name' (goals: $goal_source), $nhosts host(s), run folder $run_dir/ on each"
learner_host=0
for i in "${!H_ADDR[@]}"; do [[ ${H_LEARN[$i]} -eq 1 ]] && learner_host=$i; done
tails=(solver_learner.log)
[[ $with_setter -eq 1 ]] && tails+=(setter_learner.log)
# Where this run's lines start in the learners' logs (a resumed run appends to them).
mapfile -t tail_from < <(on_host "$learner_host" size "$run_dir" "${tails[@]}" </dev/null) || tail_from=()
started=()  # hosts with processes, for stopping on a failure
fail_start() {
  echo "launch: $1; stopping what started" >&2
  for i in "${started[@]}"; do on_host "$i" stop "$run_dir" "${H_ADDR[$i]}" "$grace" </dev/null >/dev/null 2>&1 || true; done
  exit 1
}
for i in "${!H_ADDR[@]}"; do
  procs=()
  if [[ ${H_LEARN[$i]} -eq 1 ]]; then
    procs+=(solver_learner)
    [[ $with_setter -eq 1 ]] && procs+=(setter_learner)
  fi
  for k in "${!A_IDS[@]}"; do [[ ${A_HOST[$k]} -eq $i ]] && procs+=("actor:${A_IDS[$k]}"); done
  [[ ${#procs[@]} -gt 0 ]] || { echo "launch: $(host_label "$i"): nothing to run"; continue; }
  mapfile -d '' -t hs < <(host_sets "$i")
  cfg=$config
  if ! is_local "$i"; then
    # What the host reads, in one ssh session (each costs a login): the config, the peers file
    # and its own security folder.
    cfg=$remote_config
    files=(launch/config.yaml launch/peers)
    [[ $secure -eq 1 ]] && files+=("security/hosts/${H_ADDR[$i]}")
    tar -C "$run_dir" -cf - "${files[@]}" | on_host "$i" untar "$run_dir" \
      || fail_start "cannot copy the config, peers and security files to $(host_label "$i") (ssh: ${SSC_SSH:-ssh})"
  fi
  echo "launch: $(host_label "$i") in $(host_dir "$i"):"
  out=$(on_host "$i" start "$run_dir" "${H_ADDR[$i]}" "$bin" "$cfg" "$resume" "${procs[@]}" -- "${hs[@]}" </dev/null) \
    || fail_start "starting on $(host_label "$i") failed"
  started+=("$i")
  sed 's/^/  /' <<<"$out"
done
echo "launch: keepers' log: $run_dir/launcher.log on each host; pids: $run_dir/pids/<host>/; Cyclone DDS config: $run_dir/launch/cyclonedds.<host>.xml"
echo "launch: stop with deploy/stop.sh $run_dir; scale with deploy/scale.sh $run_dir +N|-N; gather with deploy/collect.sh $run_dir"
[[ $detach -eq 1 ]] && exit 0

# Following: the learners' progress lines, and the end of the run.
on_host "$learner_host" tail "$run_dir" "${H_ADDR[$learner_host]}" "${tail_from[@]}" </dev/null &
tail_job=$!
kill_tree() {  # kill_tree PID: the process and everything below it
  local c
  for c in $(ps -o pid= --ppid "$1" 2>/dev/null); do kill_tree "$c"; done
  kill "$1" 2>/dev/null || true
}
end_follow() { kill_tree "$tail_job"; wait "$tail_job" 2>/dev/null || true; }
trap 'echo "launch: interrupted, stopping $name everywhere"; end_follow; stop_hosts "$grace" || true; exit 130' INT TERM

status=0
polls=0
while :; do
  sleep 2
  polls=$((polls + 1))
  # An unanswered query (ssh down for a while) ends nothing: the keepers run on without us.
  if ! report=$(on_host "$learner_host" status "$run_dir" "${H_ADDR[$learner_host]}" </dev/null 2>/dev/null); then
    [[ $((polls % 15)) -eq 1 ]] && echo "launch: no answer from $(host_label "$learner_host"); its processes run on, still asking"
    continue
  fi
  learner=$(awk '$1 == "solver_learner"' <<<"$report")
  read -r _ lstate _ lrc _ <<<"${learner:-solver_learner lost - - 0}"
  if [[ "$lstate" == exited || "$lstate" == stopped || "$lstate" == lost ]]; then
    [[ "$lrc" =~ ^[0-9]+$ ]] && status=$lrc || status=1
    echo "launch: solver_learner $lstate (exit $lrc), stopping the others"
    break
  fi
  # The actors' state on every host, every 5th poll for the ssh ones.
  live=0
  for i in "${!H_ADDR[@]}"; do
    [[ ${H_ACTS[$i]} -eq 1 ]] || continue
    if ! is_local "$i" && [[ $((polls % 5)) -ne 0 ]]; then live=$((live + 1)); continue; fi
    if report=$(on_host "$i" status "$run_dir" "${H_ADDR[$i]}" </dev/null 2>/dev/null); then
      n=$(awk '$1 ~ /^actor_/ && ($2 == "running" || $2 == "restarting")' <<<"$report" | wc -l)
    else
      n=1  # no answer: counted as running
    fi
    live=$((live + n))
  done
  if [[ $live -eq 0 ]]; then
    echo "launch: every actor finished its frame budget, stopping the learners"
    break
  fi
done
end_follow
trap - INT TERM
stop_hosts "$grace" || [[ $status -ne 0 ]] || status=1
exit "$status"
