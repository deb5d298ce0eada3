#!/usr/bin/env bash
# Gathers every ssh host's run folder of an experiment (logs, metrics, checkpoints, configs)
# onto this machine, so the plots and the metrics tools cover the whole run.
#
#   deploy/collect.sh NAME|RUN_DIR [--hosts FILE]
#
# Host H's folder lands in RUN_DIR/hosts/H/ (replacing an earlier copy); each of its processes'
# files (<process>.log, .metrics.jsonl, .stderr) is also linked into RUN_DIR/ when this machine
# has no file of that name, so RUN_DIR/ holds every process of the run. Over the same ssh as
# launch.sh ($SSC_SSH), as a tar stream: nothing beyond ssh and tar is needed.
set -euo pipefail
SSC_TOOL=collect
source "$(dirname "$0")/lib/common.sh"
cd "$SSC_REPO"
[[ $# -ge 1 ]] || { echo "usage: $0 NAME|RUN_DIR [--hosts FILE]" >&2; exit 2; }
find_run "$1"
shift
while [[ $# -gt 0 ]]; do
  case "$1" in
    --hosts) [[ $# -ge 2 ]] || die "--hosts needs a file"; parse_hosts "$2" 1; shift 2 ;;
    *) die "unknown argument '$1'" ;;
  esac
done
dest_root=$S_LOCAL_RUN_DIR/hosts
got=0
for i in "${!H_ADDR[@]}"; do
  is_local "$i" && continue
  dest=$dest_root/${H_ADDR[$i]}
  rm -rf "$dest.new"
  mkdir -p "$dest.new"
  if ! on_host "$i" pack "$S_RUN_DIR" </dev/null | tar -C "$dest.new" -xf -; then
    rm -rf "$dest.new"
    echo "collect: $(host_label "$i"): failed, skipped" >&2
    continue
  fi
  rm -rf "$dest"
  mv "$dest.new" "$dest"
  files=0 linked=0
  for f in "$dest"/*.log "$dest"/*.metrics.jsonl "$dest"/*.stderr; do
    [[ -e "$f" ]] || continue
    files=$((files + 1))
    b=$(basename "$f")
    [[ "$b" == launcher.log ]] && continue
    if [[ ! -e "$S_LOCAL_RUN_DIR/$b" || -L "$S_LOCAL_RUN_DIR/$b" ]]; then
      ln -sfn "hosts/${H_ADDR[$i]}/$b" "$S_LOCAL_RUN_DIR/$b"
      linked=$((linked + 1))
    fi
  done
  echo "collect: $(host_label "$i") -> $dest/ ($(du -sh "$dest" | cut -f1), $files log/metrics files, $linked linked into $S_LOCAL_RUN_DIR/)"
  got=$((got + 1))
done
echo "collect: $got ssh host(s) gathered into $dest_root/"
