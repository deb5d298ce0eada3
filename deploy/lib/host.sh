#!/usr/bin/env bash
# One host's part of an experiment, run in the repository folder of that host (directly, or by
# deploy/lib/common.sh's on_host over ssh). Every process runs under its own keeper
# (deploy/lib/keep.sh, detached with setsid, so it outlives the ssh session); the keepers' pid
# files are in RUN_DIR/pids/HOST/ (HOST: the address in the hosts file), so hosts that share a
# run folder (a shared home) keep theirs apart.
#
#   host.sh start RUN_DIR HOST BIN CONFIG RESUME PROC... -- [--set k=v ...]
#       PROC: solver_learner | setter_learner | actor:ID. Prints "PROC pid PID log PATH" per
#       process. Refuses when a process of the experiment still runs here.
#   host.sh add ...                          the same, into a running experiment (scale.sh)
#   host.sh stop RUN_DIR HOST GRACE_S [PROC...]  SIGTERM, SIGKILL after GRACE_S (all if none named)
#   host.sh status RUN_DIR HOST              "PROC STATE PID EXIT RESTARTS" per process
#   host.sh untar DIR                        unpacks a tar from stdin into DIR (launch's files)
#   host.sh size RUN_DIR FILE...             "FILE:BYTES" per file (0 when absent)
#   host.sh tail RUN_DIR HOST FILE:OFFSET... follows the files from OFFSET (tail -F) until killed
#   host.sh pack RUN_DIR                     tar of RUN_DIR (its hosts/ folder left out) on stdout
set -euo pipefail
cd "$(dirname "$0")/../.."
SSC_TOOL="host.sh($(hostname))"
die() { echo "$SSC_TOOL: $*" >&2; exit 2; }
[[ $# -ge 1 ]] || die "usage: host.sh start|add|stop|status|untar|size|tail|pack ..."
cmd=$1
shift

abs() { if [[ "$1" == /* ]]; then echo "$1"; else echo "$PWD/$1"; fi; }
alive() { [[ -n "${1:-}" ]] && kill -0 "$1" 2>/dev/null; }
pid_of() { cat "$1" 2>/dev/null || true; }

# state PIDS_DIR PROC: running | restarting | exited | stopped | lost (its keeper died: killed
# from outside, or the machine rebooted) and the child's pid and exit code.
proc_state() {
  local p=$1 proc=$2 keeper child rc="-"
  keeper=$(pid_of "$p/$proc.keeper")
  child=$(pid_of "$p/$proc.pid")
  [[ -f "$p/$proc.exit" ]] && rc=$(cat "$p/$proc.exit")
  local restarts
  restarts=$(cat "$p/$proc.restarts" 2>/dev/null || echo 0)
  if alive "$keeper"; then
    if alive "$child"; then
      echo "$proc running ${child:--} $rc $restarts"
    else
      echo "$proc restarting ${child:--} $rc $restarts"
    fi
  elif [[ -f "$p/$proc.stop" ]]; then
    echo "$proc stopped ${child:--} $rc $restarts"
  elif [[ "$rc" != "-" ]]; then
    echo "$proc exited ${child:--} $rc $restarts"
  elif alive "$child"; then
    echo "$proc unkept ${child} - $restarts"   # keeper gone, process still there
  else
    echo "$proc lost ${child:--} - $restarts"
  fi
}

procs_in() {  # every process with a keeper pid file in PIDS_DIR
  local f
  for f in "$1"/*.keeper; do [[ -e "$f" ]] && basename "$f" .keeper; done
  return 0
}

case "$cmd" in
  start|add)
    [[ $# -ge 6 ]] || die "usage: host.sh $cmd RUN_DIR HOST BIN CONFIG RESUME PROC... -- [--set k=v ...]"
    run_dir=$1 host=$2 bin=$3 config=$4 resume=$5
    shift 5
    procs=()
    while [[ $# -gt 0 && "$1" != -- ]]; do procs+=("$1"); shift; done
    [[ $# -gt 0 ]] && shift
    sets=("$@")
    [[ -f "$config" ]] || die "config '$config' not found in $PWD"
    for exe in solver_learner setter_learner actor; do
      [[ -x "$bin/$exe" ]] || die "'$bin/$exe' missing in $PWD (build there, or give --bin / dir= for this host)"
    done
    p=$run_dir/pids/$host
    mkdir -p "$p"
    if [[ $cmd == start ]]; then
      # A new launch: nothing of the experiment may still run here; the last launch's pid files go.
      for proc in $(procs_in "$p"); do
        state=$(proc_state "$p" "$proc")
        case "$state" in
          *" running "*|*" restarting "*|*" unkept "*) die "$proc of this experiment still runs here (${state}); deploy/stop.sh first" ;;
        esac
      done
      rm -f "$p"/*
    fi
    # This host's Cyclone DDS config as every process of it will generate it (peers, interface):
    # a bad transport.interface fails here, before anything starts.
    if [[ -x "$bin/dds_probe" ]]; then
      xml=$run_dir/launch/cyclonedds.$host.xml
      mkdir -p "$run_dir/launch"
      "$bin/dds_probe" xml --config "$config" "${sets[@]}" >"$xml.tmp" 2>"$xml.err" || die "$(grep -v '^$' "$xml.err" | tail -n 1)"
      mv "$xml.tmp" "$xml"
      rm -f "$xml.err"
    fi
    for spec in "${procs[@]}"; do
      proc=${spec/:/_}
      if [[ "$resume" == 1 && "$proc" == *_learner ]]; then
        model=${proc%_learner}
        compgen -G "$run_dir/checkpoints/$model/ckpt-*.ssc" >/dev/null \
          || die "--resume: no $model checkpoint in $(abs "$run_dir")/checkpoints/$model/ (start without --resume)"
      fi
      state=$(proc_state "$p" "$proc")
      case "$state" in
        *" running "*|*" restarting "*|*" unkept "*) die "$proc of this experiment already runs here (${state}); deploy/stop.sh first" ;;
      esac
    done
    for spec in "${procs[@]}"; do
      proc=${spec/:/_}
      case "$spec" in
        solver_learner) model=solver; args=("$bin/solver_learner" --config "$config" "${sets[@]}") ;;
        setter_learner) model=setter; args=("$bin/setter_learner" --config "$config" "${sets[@]}") ;;
        actor:*) model=-; args=("$bin/actor" --config "$config" "${sets[@]}" --id "${spec#actor:}") ;;
        *) die "unknown process '$spec'" ;;
      esac
      rm -f "$p/$proc.pid" "$p/$proc.exit" "$p/$proc.stop" "$p/$proc.restarts"
      setsid nohup deploy/lib/keep.sh "$run_dir" "$proc" "$model" "$resume" "$host" -- "${args[@]}" \
        >>"$run_dir/launcher.log" 2>&1 </dev/null &
    done
    # Report each process's pid once its keeper has started it.
    for spec in "${procs[@]}"; do
      proc=${spec/:/_}
      for _ in $(seq 100); do [[ -s "$p/$proc.pid" ]] && break; sleep 0.05; done
      echo "$proc pid $(pid_of "$p/$proc.pid") log $(abs "$run_dir")/$proc.log"
    done
    ;;

  stop)
    [[ $# -ge 3 ]] || die "usage: host.sh stop RUN_DIR HOST GRACE_S [PROC...]"
    run_dir=$1 grace=$3
    p=$run_dir/pids/$2
    shift 3
    [[ -d "$p" ]] || { echo "nothing of this experiment here ($(abs "$p") missing)"; exit 0; }
    if [[ $# -gt 0 ]]; then procs=("$@"); else mapfile -t procs < <(procs_in "$p"); fi
    # The stop marker first: a keeper that sees its process exit after it does not restart it.
    targets=() ended=()
    for proc in "${procs[@]}"; do
      [[ -f "$p/$proc.keeper" ]] || continue
      keeper=$(pid_of "$p/$proc.keeper")
      child=$(pid_of "$p/$proc.pid")
      if ! alive "$keeper" && ! alive "$child"; then ended+=("$proc"); targets+=("$proc"); continue; fi
      touch "$p/$proc.stop"
      if alive "$keeper"; then
        kill -TERM "$keeper" 2>/dev/null || true   # it passes SIGTERM on to its process
      elif alive "$child"; then
        kill -TERM "$child" 2>/dev/null || true
      fi
      targets+=("$proc")
    done
    deadline=$((SECONDS + grace))
    while :; do
      left=0
      for proc in "${targets[@]}"; do
        alive "$(pid_of "$p/$proc.keeper")" && left=1
        alive "$(pid_of "$p/$proc.pid")" && left=1
      done
      [[ $left -eq 0 || $SECONDS -ge $deadline ]] && break
      sleep 0.1
    done
    for proc in "${targets[@]}"; do
      if [[ " ${ended[*]} " == *" $proc "* ]]; then
        echo "$proc had ended, exit $(cat "$p/$proc.exit" 2>/dev/null || echo "-")"
        continue
      fi
      killed=""
      for f in pid keeper; do
        q=$(pid_of "$p/$proc.$f")
        if alive "$q"; then kill -KILL "$q" 2>/dev/null || true; killed=" (SIGKILL after ${grace} s)"; fi
      done
      rc=$(cat "$p/$proc.exit" 2>/dev/null || echo "-")
      echo "$proc stopped, exit $rc$killed"
    done
    ;;

  status)
    [[ $# -eq 2 ]] || die "usage: host.sh status RUN_DIR HOST"
    p=$1/pids/$2
    [[ -d "$p" ]] || exit 0
    for proc in $(procs_in "$p"); do proc_state "$p" "$proc"; done
    ;;

  untar)
    [[ $# -eq 1 ]] || die "usage: host.sh untar DIR"
    mkdir -p "$1"
    exec tar -C "$1" -xf -
    ;;

  size)
    [[ $# -ge 2 ]] || die "usage: host.sh size RUN_DIR FILE..."
    run_dir=$1
    shift
    for f in "$@"; do echo "$f:$(stat -c %s "$run_dir/$f" 2>/dev/null || echo 0)"; done
    ;;

  tail)
    [[ $# -ge 3 ]] || die "usage: host.sh tail RUN_DIR HOST FILE:OFFSET..."
    run_dir=$1 host=$2
    shift 2
    trap 'kill $(jobs -p) 2>/dev/null; exit 0' TERM INT HUP
    # Ends with the solver learner's keeper too (an ssh session's tail is not always told that
    # its reader went away).
    keeper=$(pid_of "$run_dir/pids/$host/solver_learner.keeper")
    for f in "$@"; do tail -c +$((${f##*:} + 1)) ${keeper:+--pid=$keeper} -F "$run_dir/${f%:*}" 2>/dev/null & done
    wait
    ;;

  pack)
    [[ $# -eq 1 ]] || die "usage: host.sh pack RUN_DIR"
    [[ -d "$1" ]] || die "no run folder $(abs "$1") here"
    exec tar -C "$1" --exclude=./hosts --exclude='*.tmp' -cf - .
    ;;

  *) die "unknown command '$cmd'" ;;
esac
