#!/usr/bin/env bash
# Multi-process DDS tests on localhost, driven through dds_probe. Usage: dds_integration.sh PROBE CASE
# Each case runs in its own domain id and partition so cases can run in parallel.
set -u
probe="$1"
case_name="$2"
tmp=$(mktemp -d /tmp/ssc_dds_it.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL [$case_name]: $*" >&2; for f in "$tmp"/*; do [ -f "$f" ] && { echo "--- $f" >&2; tail -5 "$f" >&2; }; done; exit 1; }
json_field() { python3 -c 'import json,sys; print(json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])[sys.argv[2]])' "$1" "$2"; }

# Private domain per case (101..) and private partition per invocation.
declare -A domain=([trajectory]=101 [episode]=102 [params_late_joiner]=103 [discovery12]=104 [partition]=105 [sigterm]=106 [bad_input]=107 [delete_while_blocked]=108 [orphaned_writer]=109 [backpressure]=110)
common=(--set "experiment.name=it_${case_name}_$$" --set "transport.domain_id=${domain[$case_name]}" --set "experiment.run_root=$tmp/runs")

case "$case_name" in
trajectory)
  # 2 MB trajectories (100 x 72x96x3) cross intact: the receiver regenerates and compares bytes.
  timeout 60 "$probe" sub "${common[@]}" --expect 30 --seconds 40 --verify >"$tmp/sub.out" 2>"$tmp/sub.err" &
  sub=$!; pids+=($sub)
  timeout 60 "$probe" pub "${common[@]}" --count 30 --actor-id 3 >"$tmp/pub.out" 2>"$tmp/pub.err" || fail "pub exited non-zero"
  wait $sub || fail "sub exited non-zero"
  [ "$(json_field "$tmp/sub.out" received)" = 30 ] || fail "sub did not receive 30"
  [ "$(json_field "$tmp/sub.out" mismatches)" = 0 ] || fail "content mismatch"
  [ "$(json_field "$tmp/sub.out" rejected)" = 0 ] || fail "samples rejected"
  ;;
episode)
  timeout 60 "$probe" episode-sub "${common[@]}" --height 4 --width 4 --expect 40 --seconds 30 --verify >"$tmp/sub.out" 2>"$tmp/sub.err" &
  sub=$!; pids+=($sub)
  timeout 60 "$probe" episode-pub "${common[@]}" --height 4 --width 4 --count 40 --actor-id 5 >"$tmp/pub.out" 2>"$tmp/pub.err" || fail "episode-pub exited non-zero"
  wait $sub || fail "episode-sub exited non-zero"
  [ "$(json_field "$tmp/sub.out" received)" = 40 ] || fail "episode-sub did not receive 40"
  [ "$(json_field "$tmp/sub.out" mismatches)" = 0 ] || fail "content mismatch"
  ;;
params_late_joiner)
  # Versions 1..6 (1M floats each) are published before the reader exists; it must get 6 only,
  # intact, and nothing else within the settle time.
  timeout 60 "$probe" params-pub "${common[@]}" --versions 6 --blob-size 1000000 --linger-s 30 >"$tmp/pub.out" 2>"$tmp/pub.err" &
  pub=$!; pids+=($pub)
  for _ in $(seq 1 300); do [ -s "$tmp/pub.out" ] && break; sleep 0.1; done
  [ -s "$tmp/pub.out" ] || fail "params-pub did not publish"
  timeout 60 "$probe" params-sub "${common[@]}" --blob-size 1000000 --expect-version 6 --settle-s 1.5 --seconds 20 >"$tmp/sub.out" 2>"$tmp/sub.err" || fail "late joiner did not get exactly the newest snapshot"
  # A second reader with a different expected layout hash receives nothing usable.
  timeout 60 "$probe" params-sub "${common[@]}" --blob-size 1000000 --layout-hash 999 --settle-s 0.5 --seconds 3 >"$tmp/sub2.out" 2>"$tmp/sub2.err"
  python3 - "$tmp/sub2.out" <<'PY' || fail "layout mismatch not rejected"
import json, sys
o = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
assert o["versions"] == [] and o["rejects"].get("layout_mismatch", 0) >= 1, o
PY
  kill -TERM $pub; wait $pub || fail "params-pub exited non-zero after SIGTERM"
  ;;
discovery12)
  # 12 processes on one host all see each other on the status topic (unicast, participant index auto).
  for i in $(seq 1 12); do
    timeout 90 "$probe" status "${common[@]}" --actor-id "$i" --peers 12 --seconds 60 --linger-s 4 >"$tmp/st$i.out" 2>"$tmp/st$i.err" &
    pids+=($!)
  done
  for p in "${pids[@]}"; do wait "$p" || fail "a status process did not see all 12"; done
  for i in $(seq 1 12); do [ "$(json_field "$tmp/st$i.out" seen)" -ge 12 ] || fail "process $i saw too few"; done
  ;;
partition)
  # Same domain, different experiment name => different partition: nothing crosses.
  other=(--set "experiment.name=it_other_$$" --set "transport.domain_id=${domain[$case_name]}" --set "experiment.run_root=$tmp/runs")
  timeout 60 "$probe" sub "${other[@]}" --size-steps 10 --height 22 --width 22 --seconds 6 >"$tmp/other.out" 2>"$tmp/other.err" &
  o=$!; pids+=($o)
  timeout 60 "$probe" sub "${common[@]}" --size-steps 10 --height 22 --width 22 --expect 50 --seconds 20 >"$tmp/same.out" 2>"$tmp/same.err" &
  s=$!; pids+=($s)
  sleep 1
  timeout 60 "$probe" pub "${common[@]}" --size-steps 10 --height 22 --width 22 --count 50 >"$tmp/pub.out" 2>"$tmp/pub.err" || fail "pub exited non-zero"
  wait $s || fail "same-partition reader did not get 50"
  wait $o || fail "other-partition reader exited non-zero"
  [ "$(json_field "$tmp/other.out" received)" = 0 ] || fail "a reader in another partition received data"
  ;;
sigterm)
  # A reader blocked in Take (60 s timeout) ends within 2 s of SIGTERM, cleanly.
  "$probe" sub "${common[@]}" --seconds 60 >"$tmp/sub.out" 2>"$tmp/sub.err" &
  sub=$!; pids+=($sub)
  sleep 2
  kill -0 $sub 2>/dev/null || fail "reader exited early"
  t0=$(date +%s.%N)
  kill -TERM $sub
  for _ in $(seq 1 100); do kill -0 $sub 2>/dev/null || break; sleep 0.02; done
  t1=$(date +%s.%N)
  kill -0 $sub 2>/dev/null && { kill -KILL $sub; fail "reader still running 2 s after SIGTERM"; }
  wait $sub; rc=$?
  [ $rc = 0 ] || fail "reader exit code $rc after SIGTERM"
  [ "$(json_field "$tmp/sub.out" cancelled)" = True ] || fail "reader did not report cancellation"
  echo "sigterm -> exit in $(python3 -c "print(round($t1-$t0,3))") s"
  ;;
bad_input)
  # Each bad input: non-zero exit, exactly one stderr line naming the problem, no hang.
  check_bad() {
    local want="$1"; shift
    timeout 5 "$probe" sub --seconds 30 "$@" >"$tmp/bad.out" 2>"$tmp/bad.err"; rc=$?
    [ $rc != 124 ] || fail "hang on: $*"
    [ $rc != 0 ] || fail "exit 0 on: $*"
    [ "$(wc -l <"$tmp/bad.err")" = 1 ] || fail "not a one-line error on: $* ($(cat "$tmp/bad.err"))"
    grep -q -- "$want" "$tmp/bad.err" || fail "error does not name '$want': $(cat "$tmp/bad.err")"
  }
  check_bad "transport.bogus" "${common[@]}" --set transport.bogus=1
  check_bad "nosuch0" "${common[@]}" --set transport.interface=nosuch0
  check_bad "/nonexistent/hosts" "${common[@]}" --set transport.hosts_file=/nonexistent/hosts
  check_bad "transport.domain_id" --set experiment.name=x --set transport.domain_id=300
  check_bad "--no-such-flag" "${common[@]}" --no-such-flag 1
  ;;
delete_while_blocked)
  # The reader's queue is full (a slow consumer) and two writers stay blocked in dds_write when
  # the reader process ends (after --seconds, and once more by SIGTERM): it must delete its
  # readers and exit 0 within a few seconds (Cyclone 0.10 used to hang in dds_delete here).
  small=(--size-steps 10 --height 22 --width 22)
  for a in 1 2; do
    timeout 90 "$probe" pub "${common[@]}" "${small[@]}" --seconds 60 --actor-id $a >"$tmp/pub$a.out" 2>"$tmp/pub$a.err" &
    pids+=($!)
  done
  timeout 10 "$probe" sub "${common[@]}" "${small[@]}" --seconds 3 --take-max 1 --take-delay-ms 200 >"$tmp/sub.out" 2>"$tmp/sub.err"
  rc=$?
  [ $rc = 124 ] && fail "reader still running 7 s after its end (dds_delete hang)"
  [ $rc = 0 ] || fail "reader exit code $rc"
  [ "$(json_field "$tmp/sub.out" received)" -gt 0 ] || fail "reader received nothing (nothing was blocked)"
  # Same by SIGTERM mid-run.
  "$probe" sub "${common[@]}" "${small[@]}" --seconds 60 --take-max 1 --take-delay-ms 200 >"$tmp/sub2.out" 2>"$tmp/sub2.err" &
  sub=$!; pids+=($sub)
  sleep 3
  kill -0 $sub 2>/dev/null || fail "second reader exited early"
  kill -TERM $sub
  for _ in $(seq 1 250); do kill -0 $sub 2>/dev/null || break; sleep 0.02; done
  kill -0 $sub 2>/dev/null && { kill -KILL $sub; fail "reader still running 5 s after SIGTERM (dds_delete hang)"; }
  wait $sub; rc=$?
  [ $rc = 0 ] || fail "reader exit code $rc after SIGTERM"
  [ "$(json_field "$tmp/sub2.out" cancelled)" = True ] || fail "reader did not report cancellation"
  for p in "${pids[@]:0:2}"; do kill -0 "$p" 2>/dev/null || fail "a writer died while its reader went away"; done
  ;;
orphaned_writer)
  # A writer whose reader vanished (an actor whose learner stopped) keeps running, and exits 0
  # promptly on SIGTERM even though it was blocked on backpressure when the reader left.
  small=(--size-steps 10 --height 22 --width 22)
  "$probe" pub "${common[@]}" "${small[@]}" --seconds 60 --actor-id 4 >"$tmp/pub.out" 2>"$tmp/pub.err" &
  pub=$!; pids+=($pub)
  timeout 10 "$probe" sub "${common[@]}" "${small[@]}" --seconds 3 --take-max 1 --take-delay-ms 200 >"$tmp/sub.out" 2>"$tmp/sub.err" || fail "reader did not exit cleanly"
  sleep 2
  kill -0 $pub 2>/dev/null || fail "writer exited after its reader went away"
  kill -TERM $pub
  for _ in $(seq 1 400); do kill -0 $pub 2>/dev/null || break; sleep 0.02; done
  kill -0 $pub 2>/dev/null && { kill -KILL $pub; fail "writer still running 8 s after SIGTERM"; }
  wait $pub; rc=$?
  [ $rc = 0 ] || fail "writer exit code $rc after SIGTERM"
  [ "$(json_field "$tmp/pub.out" sent)" -gt 0 ] || fail "writer sent nothing"
  ;;
backpressure)
  # A slow reader (20 ms per sample) makes the writer wait instead of losing samples: with a
  # write timeout far above the reader's pace every sample arrives and none is dropped.
  small=(--size-steps 10 --height 22 --width 22 --set transport.trajectory_queue=4 --set transport.write_timeout_s=30)
  timeout 60 "$probe" sub "${common[@]}" "${small[@]}" --expect 150 --seconds 50 --verify --take-max 1 --take-delay-ms 20 >"$tmp/sub.out" 2>"$tmp/sub.err" &
  sub=$!; pids+=($sub)
  # --hold-s: the last samples are acknowledged on receipt but still wait for room in the full
  # reader; deleting their writer at once would drop them (Cyclone semantics, common/dds/README.md).
  timeout 60 "$probe" pub "${common[@]}" "${small[@]}" --count 150 --actor-id 6 --hold-s 5 >"$tmp/pub.out" 2>"$tmp/pub.err" || fail "pub exited non-zero"
  wait $sub || fail "sub exited non-zero"
  [ "$(json_field "$tmp/sub.out" received)" = 150 ] || fail "reader did not receive all 150"
  [ "$(json_field "$tmp/sub.out" mismatches)" = 0 ] || fail "content mismatch"
  [ "$(json_field "$tmp/sub.out" missing_sequences)" = 0 ] || fail "sequence holes: $(json_field "$tmp/sub.out" first_missing)"
  [ "$(json_field "$tmp/pub.out" sent)" = 150 ] || fail "writer did not send 150"
  [ "$(json_field "$tmp/pub.out" drops)" = 0 ] || fail "writer dropped samples"
  ;;
*)
  fail "unknown case"
  ;;
esac
echo "PASS [$case_name]"
