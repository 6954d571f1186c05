#!/usr/bin/env bash
# The full-size load probes of `vidloc serve` (issue #23; crates/vidloc-serve/tests/probe.rs): 150
# concurrent ~8 MiB bodies under the default memory budget (peak RSS must stay ≤ 1 GiB), 3000
# half-sent connections against the default timeouts while a normal client streams, four clients
# posting 20000×20000 PNG bombs while a normal session streams (latency quantiles), and the memory
# of 256 sessions. Each probe runs alone in its own process, so that its RSS is its own; the smoke
# forms of the same probes run in every `cargo test`. Prints one line of numbers per probe.
#   scripts/serve-probe.sh [PROBE_NAME_FILTER]
set -euo pipefail
FILTER=${1:-probe_}
# 3000 connections need as many file descriptors on each side (the clients live in the test).
ulimit -n 16384 2>/dev/null || ulimit -n "$(ulimit -Hn)"
echo "# $(uptime); ulimit -n $(ulimit -n)"
cargo test --release -q -p vidloc-serve --test probe --no-run
for probe in probe_150_concurrent_8_mib_bodies probe_3000_slow_connections \
             probe_4_bombs_against_a_normal_session probe_4_large_frames_against_a_normal_session \
             probe_memory_of_256_sessions; do
  [[ $probe == *$FILTER* ]] || continue
  status=0
  out=$(cargo test --release -q -p vidloc-serve --test probe -- --ignored --exact "$probe" --nocapture 2>&1) \
    || status=$?
  grep -E '^(bodies|slow connections|bombs|sessions):|panicked' <<<"$out" || true
  if [[ $status -ne 0 ]]; then echo "$probe FAILED"; failed=1; fi
done
echo "# $(uptime)"
exit "${failed:-0}"
