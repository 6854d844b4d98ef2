#!/usr/bin/env bash
# Runs every cargo-fuzz target of fuzz/ for a bounded time each (default 60 s; first
# argument to change it). Needs `cargo install cargo-fuzz`; RUSTC_BOOTSTRAP lets a stable
# toolchain take the sanitizer flags. A crash leaves its input under fuzz/artifacts/TARGET/
# and stops the script with a non-zero status.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
export RUSTC_BOOTSTRAP=1
for target in $(cargo fuzz list); do
    echo "== $target: ${seconds} s"
    # A per-input memory cap well under the machine's, so a huge allocation is a finding.
    cargo fuzz run "$target" -- -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10
done
