#!/usr/bin/env bash
# Adds or removes actors of a running experiment started by deploy/launch.sh.
#
#   deploy/scale.sh NAME|RUN_DIR +N|-N
#
# +N starts N actors with the lowest ids no live actor holds, each on the actor host that runs
# the fewest; -N stops the N live actors with the highest ids (SIGTERM; their keepers do not
# restart them). At least one actor stays.
set -euo pipefail
SSC_TOOL=scale
source "$(dirname "$0")/lib/common.sh"
cd "$SSC_REPO"
[[ $# -eq 2 && "$2" =~ ^[+-][0-9]+$ ]] || { echo "usage: $0 NAME|RUN_DIR +N|-N" >&2; exit 2; }
find_run "$1"
delta=$2
n=${delta:1}
[[ $n -ge 1 && $n -le 64 ]] || die "N must be 1..64, got $n"

# The live actors: id and host, from every actor host's pid files.
declare -A live_host=()
declare -A per_host=()
for i in "${!H_ADDR[@]}"; do
  [[ ${H_ACTS[$i]} -eq 1 ]] || continue
  per_host[$i]=0
  status=$(on_host "$i" status "$S_RUN_DIR" "${H_ADDR[$i]}" </dev/null) || die "cannot ask $(host_label "$i") for its processes"
  while read -r proc state _; do
    [[ "$proc" == actor_* && ( "$state" == running || "$state" == restarting ) ]] || continue
    live_host[${proc#actor_}]=$i
    per_host[$i]=$((per_host[$i] + 1))
  done <<<"$status"
done
[[ ${#per_host[@]} -gt 0 ]] || die "$S_NAME has no actor hosts"

if [[ $delta == +* ]]; then
  declare -A add=()  # host -> ids
  id=0
  for ((k = 0; k < n; k++)); do
    while [[ -n "${live_host[$id]:-}" ]]; do id=$((id + 1)); done
    best=""
    for i in "${!per_host[@]}"; do
      if [[ -z "$best" || ${per_host[$i]} -lt ${per_host[$best]} || (${per_host[$i]} -eq ${per_host[$best]} && $i -lt $best) ]]; then best=$i; fi
    done
    live_host[$id]=$best
    per_host[$best]=$((per_host[$best] + 1))
    add[$best]="${add[$best]:-} actor:$id"
    A_IDS+=("$id") A_HOST+=("$best")
  done
  for i in "${!add[@]}"; do
    mapfile -d '' -t hs < <(host_sets "$i")
    cfg=$S_CONFIG
    is_local "$i" || cfg=$S_REMOTE_CONFIG
    read -ra procs <<<"${add[$i]}"
    echo "scale: adding ${procs[*]/actor:/actor_} on $(host_label "$i")"
    on_host "$i" add "$S_RUN_DIR" "${H_ADDR[$i]}" "$S_BIN" "$cfg" 0 "${procs[@]}" -- "${hs[@]}" </dev/null | sed 's/^/  /'
  done
  save_state "$S_STATE"
else
  ids=$(printf '%s\n' "${!live_host[@]}" | sort -n)
  count=$(wc -w <<<"$ids")
  [[ $n -lt $count ]] || die "$S_NAME has $count live actor(s); -$n would leave none (deploy/stop.sh stops the experiment)"
  declare -A drop=()
  for id in $(tail -n "$n" <<<"$ids"); do drop[${live_host[$id]}]="${drop[${live_host[$id]}]:-} actor_$id"; done
  for i in "${!drop[@]}"; do
    read -ra procs <<<"${drop[$i]}"
    echo "scale: stopping ${procs[*]} on $(host_label "$i")"
    on_host "$i" stop "$S_RUN_DIR" "${H_ADDR[$i]}" "$S_GRACE" "${procs[@]}" </dev/null | sed 's/^/  /'
  done
fi
