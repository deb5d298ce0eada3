#!/usr/bin/env bash
# Transport benchmark: synthetic trajectories of the real sizes (100 x 72x96x3 uint8 ~2.1 MB and
# 100 x 22x22x3 ~150 kB) from 1 and from 4 writer processes into one reader process over
# loopback, and in the same run ddsperf (the Cyclone DDS ceiling) with the same payload size,
# the same generated XML and the same process layout. Prints one JSON line.
#   usage: [ROUNDS=5] run_transport_bench.sh [BUILD_DIR]   (default build/release)
set -u
build="${1:-build/release}"
probe="$build/bin/dds_probe"
[ -x "$probe" ] || { echo "run_transport_bench: $probe not found (build dds_probe first)" >&2; exit 2; }
command -v ddsperf >/dev/null || { echo "run_transport_bench: ddsperf not installed (cyclonedds-tools)" >&2; exit 2; }
tmp=$(mktemp -d /tmp/ssc_bench.XXXXXX)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; rm -rf "$tmp"' EXIT
domain=150
common=(--set "experiment.name=bench_$$" --set "transport.domain_id=$domain" --set "experiment.run_root=$tmp/runs")
"$probe" xml "${common[@]}" >"$tmp/cyclonedds.xml" || exit 2

# run_case NAME H W WRITERS COUNT_PER_WRITER -> $tmp/NAME.sub.json
run_case() {
  local name=$1 h=$2 w=$3 writers=$4 count=$5
  local shape=(--size-steps 100 --height "$h" --width "$w")
  timeout 120 "$probe" sub "${common[@]}" "${shape[@]}" --expect $((writers * count)) --seconds 100 \
    >"$tmp/$name.sub.json" 2>"$tmp/$name.sub.err" &
  local sub=$!
  local pubs=()
  for i in $(seq 1 "$writers"); do
    timeout 120 "$probe" pub "${common[@]}" "${shape[@]}" --actor-id "$i" --count "$count" \
      >"$tmp/$name.pub$i.json" 2>"$tmp/$name.pub$i.err" &
    pubs+=($!)
  done
  for p in "${pubs[@]}"; do wait "$p"; done
  wait $sub || { echo "run_transport_bench: case $name failed: $(cat "$tmp/$name.sub.err")" >&2; exit 1; }
}

# ddsperf at its best: with the malloc tuning our processes apply (common/dds/node.cc), as
# glibc tunables. Without it each 2 MB buffer is a fresh mmap, and here ddsperf then drops into
# slow stretches (0.4-3.7 GB/s instead of ~4.5 GB/s at 2 MB).
export GLIBC_TUNABLES=glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=268435456

# ddsperf_case NAME BYTES WRITERS SECONDS -> $tmp/NAME.ddsperf (subscriber output)
ddsperf_case() {
  local name=$1 bytes=$2 writers=$3 secs=$4
  CYCLONEDDS_URI="file://$tmp/cyclonedds.xml" timeout $((secs + 20)) ddsperf -i $domain -D $((secs + 2)) \
    -Qminmatch:$writers -Qinitwait:10 sub >"$tmp/$name.ddsperf" 2>&1 &
  local sub=$!
  local pubs=()
  for _ in $(seq 1 "$writers"); do
    CYCLONEDDS_URI="file://$tmp/cyclonedds.xml" timeout $((secs + 20)) ddsperf -i $domain -D "$secs" \
      -Qminmatch:1 -Qinitwait:10 pub size "$bytes" >/dev/null 2>&1 &
    pubs+=($!)
  done
  for p in "${pubs[@]}"; do wait "$p"; done
  wait $sub
}

payload() { python3 -c 'import json,sys; print(int(json.loads(open(sys.argv[1]).read())["payload_bytes"]))' "$1"; }

# Counts sized for runs of about 6 s like the ddsperf ones; both sides are then rated the same
# way, by the median of their full seconds (the sub's steady_bytes_per_s). The machine's speed
# drifts by 20-30% over minutes, so each case alternates ours and ddsperf ROUNDS times; a
# round's ratio compares two runs seconds apart, and the case's ratio is the median of those
# (paired) ratios. The ratio of the two medians over rounds is printed too.
rounds="${ROUNDS:-5}"
for r in $(seq 1 "$rounds"); do
  run_case "big1.$r" 72 96 1 10000
  ddsperf_case "big1.$r" "$(payload "$tmp/big1.$r.sub.json")" 1 6
  run_case "big4.$r" 72 96 4 2500
  ddsperf_case "big4.$r" "$(payload "$tmp/big4.$r.sub.json")" 4 6
  run_case "small1.$r" 22 22 1 60000
  ddsperf_case "small1.$r" "$(payload "$tmp/small1.$r.sub.json")" 1 6
  run_case "small4.$r" 22 22 4 18000
  ddsperf_case "small4.$r" "$(payload "$tmp/small4.$r.sub.json")" 4 6
done

python3 - "$tmp" "$rounds" <<'PY'
import json, re, statistics, sys
tmp, rounds = sys.argv[1], int(sys.argv[2])
out = {"bench": "transport", "unit_bytes_per_s": "payload bytes per second received by one reader process",
       "rounds": rounds,
       "method": "a run is rated by its median full second; ours and ddsperf alternate; ratio = median over rounds of (ours / ddsperf of the same round)"}
def ddsperf_steady(path):
    # ddsperf sub prints one line per second: "... delta N lost L rate R kS/s M Mb/s (...)".
    rates = []
    for line in open(path):
        m = re.search(r"delta (\d+) lost \d+ rate ([\d.]+) kS/s ([\d.]+) Mb/s", line)
        if m and int(m.group(1)) > 0:
            rates.append(float(m.group(3)) * 1e6 / 8)
    # Drop the ramp-up and the tail second; the median of the steady seconds is the ceiling.
    steady = rates[1:-1] if len(rates) > 3 else rates
    return (statistics.median(steady) if steady else 0.0), rates
for name, label in [("big1", "2MB_1writer"), ("big4", "2MB_4writers"), ("small1", "150kB_1writer"), ("small4", "150kB_4writers")]:
    subs = [json.load(open(f"{tmp}/{name}.{r}.sub.json")) for r in range(1, rounds + 1)]
    dps = [ddsperf_steady(f"{tmp}/{name}.{r}.ddsperf") for r in range(1, rounds + 1)]
    ours = statistics.median(s["steady_bytes_per_s"] for s in subs)
    base = statistics.median(d[0] for d in dps)
    out[label] = {
        "payload_bytes": int(subs[0]["payload_bytes"]),
        "samples_per_round": subs[0]["received"],
        "samples_per_s": round(statistics.median(s["samples_per_s"] for s in subs), 1),
        "bytes_per_s": round(statistics.median(s["bytes_per_s"] for s in subs)),
        "steady_bytes_per_s": round(ours),
        "ddsperf_bytes_per_s": round(base),
        "ratio": round(statistics.median(s["steady_bytes_per_s"] / d[0] for s, d in zip(subs, dps) if d[0] > 0), 3),
        "round_ratios": [round(s["steady_bytes_per_s"] / d[0], 3) if d[0] else None for s, d in zip(subs, dps)],
        "ratio_of_medians": round(ours / base, 3) if base else None,
        "rounds_gbytes_per_s": [round(s["steady_bytes_per_s"] / 1e9, 2) for s in subs],
        "ddsperf_rounds_gbytes_per_s": [round(d[0] / 1e9, 2) for d in dps],
        "ddsperf_seconds_gbytes_per_s": [[round(x / 1e9, 2) for x in d[1]] for d in dps],
        "rejected": sum(s["rejected"] for s in subs),
        "missing_sequences": sum(s["missing_sequences"] for s in subs),
    }
print(json.dumps(out))
PY
