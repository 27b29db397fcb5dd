#!/usr/bin/env bash
# assistopt against its LibTorch peer in the same run (issue 13): runs assistopt_bench and
# assistopt_bench_libtorch back to back, alternating, with the same filter and minimum time,
# on one thread pinned to one core, and prints one table (CPU time per iteration, median over
# the rounds, range in brackets, and LibTorch / assistopt; CPU time, not wall time, because
# the 2-core VM is often shared with a compile). The peer exists where LibTorch is found
# (scripts/setup.sh --with-libtorch, then re-run cmake). The peer's BLAS is Debian's
# single-threaded OpenBLAS when installed (LD_LIBRARY_PATH, this process only; --system-blas
# keeps the system's libblas.so.3); assistopt's kernels use no BLAS.
#   scripts/bench_peer.sh [--build DIR] [--rounds N] [--min-time S] [--filter REGEX]
#                         [--out DIR] [--cpu N] [--system-blas] [--no-build]
# Defaults: build, 3 rounds, 0.5 s, 'BM_(ModelStep|TrainingStep|ControlStep)', DIR/bench_peer,
# CPU 0 (pick an idle one: on this VM a busy core inflates even CPU time, by steal).
set -euo pipefail
cd "$(dirname "$0")/.."
build=build
rounds=3
min_time=0.5
filter='BM_(ModelStep|TrainingStep|ControlStep)'
out=""
system_blas=0
build_first=1
cpu=0
while (($#)); do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --min-time) min_time=$2; shift 2 ;;
    --filter) filter=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --system-blas) system_blas=1; shift ;;
    --no-build) build_first=0; shift ;;
    --cpu) cpu=$2; shift 2 ;;
    *) sed -n '2,14p' "$0" >&2; exit 2 ;;
  esac
done
out=${out:-$build/bench_peer}

if [[ ! -f $build/CMakeCache.txt ]]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
if ((build_first)); then
  cmake --build "$build" --target assistopt_bench
  # The peer target exists only where the configure step found LibTorch.
  if grep -q '^Torch_DIR:PATH=/' "$build/CMakeCache.txt"; then
    cmake --build "$build" --target assistopt_bench_libtorch
  fi
fi
if [[ ! -x $build/experiments/bench/assistopt_bench_libtorch ]]; then
  echo "bench_peer: $build has no assistopt_bench_libtorch: LibTorch was not found when it was" \
    "configured (scripts/setup.sh --with-libtorch, then cmake -S . -B $build)" >&2
  exit 1
fi

pin=()
command -v taskset > /dev/null && pin=(taskset -c "$cpu")
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
peer_env=()
openblas=/usr/lib/x86_64-linux-gnu/openblas-serial
if ((!system_blas)) && [[ -f $openblas/libblas.so.3 ]]; then
  peer_env=(env "LD_LIBRARY_PATH=$openblas${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}")
fi

mkdir -p "$out"
rm -f "$out"/assistopt_*.json "$out"/libtorch_*.json
args=(--benchmark_filter="$filter" --benchmark_min_time="$min_time" --benchmark_out_format=json)
for ((r = 1; r <= rounds; ++r)); do
  echo "bench_peer: round $r of $rounds" >&2
  "${pin[@]}" "$build/experiments/assistopt_bench" "${args[@]}" \
    --benchmark_out="$out/assistopt_$r.json" > "$out/assistopt_$r.log" 2>&1
  "${peer_env[@]}" "${pin[@]}" "$build/experiments/bench/assistopt_bench_libtorch" "${args[@]}" \
    --benchmark_out="$out/libtorch_$r.json" > "$out/libtorch_$r.log" 2>&1 || {
    cat "$out/libtorch_$r.log" >&2
    exit 1
  }
done

python3 - "$out" "$rounds" "$min_time" << 'EOF' | tee "$out/table.md"
import json, statistics, subprocess, sys
out, rounds, min_time = sys.argv[1], int(sys.argv[2]), sys.argv[3]
to_us = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}
def load(side):
    times, ctx = {}, None
    for r in range(1, rounds + 1):
        with open(f"{out}/{side}_{r}.json") as f:
            doc = json.load(f)
        ctx = ctx or doc["context"]
        for b in doc["benchmarks"]:
            times.setdefault(b["name"], []).append(b["cpu_time"] * to_us[b["time_unit"]])
    return times, ctx
ours, ctx = load("assistopt")
theirs, tctx = load("libtorch")
def fmt(us):
    return f"{us / 1e3:.2f} ms" if us >= 1e3 else f"{us:.3g} us" if us < 10 else f"{us:.0f} us"
def cell(v):
    m = statistics.median(v)
    return fmt(m) + (f" [{fmt(min(v))}–{fmt(max(v))}]" if len(v) > 1 else "")
cpu = subprocess.run(["sh", "-c", "lscpu | sed -n 's/^Model name: *//p'"],
                     capture_output=True, text=True).stdout.strip()
print(f"CPU time per iteration. {ctx['date'][:10]}, {ctx['host_name']}, {cpu}, {ctx['num_cpus']} CPUs; one thread, "
      f"pinned to one core; {rounds} round(s) alternating the two binaries, --benchmark_min_time={min_time}; "
      f"LibTorch {tctx.get('libtorch', '?')} ({tctx.get('libtorch_threads', '?')}), "
      f"BLAS {tctx.get('blas', '?')}; load average at the first start "
      f"{', '.join(f'{x:.2f}' for x in ctx.get('load_avg', []))}")
print()
print("| benchmark | assistopt | LibTorch | LibTorch / assistopt |")
print("|---|---|---|---|")
for name, v in ours.items():
    if name not in theirs:
        continue
    ratio = statistics.median(theirs[name]) / statistics.median(v)
    print(f"| `{name}` | {cell(v)} | {cell(theirs[name])} | {ratio:.0f}x |")
EOF
