#!/usr/bin/env bash
# granshear's engine against a peer event-driven hard-sphere code, side by side on this machine.
#
#   bench/compare_peer.sh PEER_DIR [--quick] [--rounds R] [--systems "N:n ..."]
#                         [--collisions C] [--engine-bench PATH] [--out FILE] [--shells]
#
# PEER_DIR is a checkout of F. Smallenburg's EDMD (https://github.com/FSmallenburg/EDMD; its
# subdirectories Cell, Multi and Single each hold one single-file C program whose parameters are
# global variables at the top of the file). Nothing of the peer's code enters this repository:
# the script copies each variant into a scratch directory, sets its parameters there (FCC start,
# N, packing fraction pi n / 6, run time, no snapshots), builds it with portable `gcc -O3` (as
# granshear's Release build: no -march=native), and times it.
#
# Rates are collisions per CPU second (user + system) of the steady fluid, not of the crystal's
# melting: granshear's engine_bench times only its measured window after a melt; a peer variant is
# run twice from the same start, to a time t1 (the melt, 20 collisions per grain) and t2 = t1 plus
# the measured collisions, and its rate is the difference of collisions over the difference of
# CPU seconds. The runs are interleaved (granshear, Cell, Multi, Single, then again, R rounds) and
# compared by their medians, as the machine is shared and its load drifts.
#
# Default systems: N = 13500 at n sigma^3 = 0.25 and 0.85, N = 256000 and 1000188 at 0.25, all
# elastic (the peer has no shear); --quick: the two N = 13500 systems and a tenth of the
# collisions. Output: one line per run, then a Markdown table of medians with granshear / (the
# fastest peer variant) per system, also written to FILE with --out. --shells: each round also
# times granshear's neighbour-shell engine (engine_bench --shells, docs/engine.md), a column of
# its own with its ratio to the fastest peer.
set -euo pipefail
usage() { sed -n '2,27p' "$0"; }
[[ $# -ge 1 ]] || { usage; exit 2; }
case "$1" in -h|--help) usage; exit 0 ;; esac
peer=$(cd "$1" && pwd) || { echo "compare_peer: no directory '$1'" >&2; exit 2; }
shift
root=$(cd "$(dirname "$0")/.." && pwd)
rounds=3
systems="13500:0.25 13500:0.85 256000:0.25 1000188:0.25"
collisions=20000000
bench=$root/build/bench/engine_bench
out=""
shells=0
while (($#)); do
  case "$1" in
    --quick) systems="13500:0.25 13500:0.85"; collisions=2000000 ;;
    --rounds) rounds=$2; shift ;;
    --systems) systems=$2; shift ;;
    --collisions) collisions=$2; shift ;;
    --engine-bench) bench=$2; shift ;;
    --out) out=$2; shift ;;
    --shells) shells=1 ;;
    *) echo "compare_peer: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ -x $bench ]] || { echo "compare_peer: $bench not found; run scripts/build.sh" >&2; exit 2; }
command -v gcc >/dev/null || { echo "compare_peer: gcc not found" >&2; exit 2; }

variants=()
for v in Cell Multi Single; do
  src=$(find "$peer/$v" -maxdepth 1 -name 'md*.c' 2>/dev/null | head -1)
  [[ -n $src ]] && variants+=("$v")
done
((${#variants[@]})) || { echo "compare_peer: no Cell/, Multi/ or Single/ md*.c in $peer" >&2; exit 2; }

scratch=$(mktemp -d /tmp/compare_peer.XXXXXX)
trap 'rm -rf "$scratch"' EXIT
log=$scratch/runs.txt

# Enskog collision frequency per grain at T = 1 (m = sigma = 1), for the run times t1 and t2:
# omega = 4 n sqrt(pi) g(sigma), g from Carnahan-Starling.
run_times() {  # N n -> "t1 t2"
  /usr/bin/python3 -c '
import math, sys
N, n, C = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
phi = math.pi * n / 6
omega = 4 * n * math.sqrt(math.pi) * (1 - phi / 2) / (1 - phi) ** 3
t1 = 20 / omega
print(f"{t1:.6g} {t1 + 2 * C / (N * omega):.6g}")' "$1" "$2" "$collisions"
}

# Build one peer variant with its parameters set: variant N n maxtime -> executable path.
build_peer() {
  local v=$1 N=$2 n=$3 t=$4 dir=$scratch/$1_$2_$3_$4
  if [[ ! -x $dir/md ]]; then
    mkdir -p "$dir"
    cp "$peer/$v"/*.c "$peer/$v"/*.h "$dir/" 2>/dev/null || cp "$peer/$v"/*.c "$dir/"
    local src
    src=$(find "$dir" -maxdepth 1 -name 'md*.c' | head -1)
    local phi
    phi=$(/usr/bin/python3 -c "import math; print(repr(math.pi * $n / 6))")
    sed -i -E \
      -e "s/^double maxtime = [^;]*;/double maxtime = $t;/" \
      -e "s/^int makesnapshots = [^;]*;/int makesnapshots = 0;/" \
      -e "s/^int initialconfig = [^;]*;/int initialconfig = 1;/" \
      -e "s/^double packfrac = [^;]*;/double packfrac = $phi;/" \
      -e "s/^int N = [^;]*;/int N = $N;/" "$src"
    for key in "double maxtime = $t;" "int initialconfig = 1;" "int N = $N;"; do
      grep -qF "$key" "$src" || { echo "compare_peer: cannot set '$key' in $v/$(basename "$src")" >&2; exit 2; }
    done
    (cd "$dir" && gcc -O3 -o md "$(basename "$src")" -lm) >&2
  fi
  echo "$dir/md"
}

# CPU seconds and final collision count of one peer run: exe -> "cpu collisions"
time_peer() {
  local dir
  dir=$(dirname "$1")
  (cd "$dir" && /usr/bin/time -f "%U %S" -o time.txt ./md > out.txt)
  local cpu coll
  cpu=$(awk '{print $1 + $2}' "$dir/time.txt")
  coll=$(grep -o 'Collisions: [0-9]*' "$dir/out.txt" | tail -1 | awk '{print $2}')
  echo "$cpu ${coll:-0}"
}

granshear_rate() {  # N n [engine_bench options] -> collisions per CPU second (measured window)
  local system=dilute_elastic
  local scale
  scale=$(/usr/bin/python3 -c "print($collisions / (100 * $1))")
  "$bench" --only "$system" --n "$1" --density "$2" --scale "$scale" "${@:3}" | /usr/bin/python3 -c \
    'import json, sys; r = json.loads(sys.stdin.readline()); print(r["collisions_per_cpu_second"], r["peak_resident_bytes_per_particle"])'
}

echo "compare_peer: peer $peer (variants ${variants[*]}), engine_bench $bench, $rounds rounds," \
  "$collisions collisions measured per run; machine: $(nproc) cores, $(uname -r)" >&2
for sys in $systems; do
  N=${sys%%:*} n=${sys##*:}
  read -r t1 t2 < <(run_times "$N" "$n")
  for v in "${variants[@]}"; do
    build_peer "$v" "$N" "$n" "$t1" >/dev/null
    build_peer "$v" "$N" "$n" "$t2" >/dev/null
  done
done
for r in $(seq "$rounds"); do
  for sys in $systems; do
    N=${sys%%:*} n=${sys##*:}
    read -r t1 t2 < <(run_times "$N" "$n")
    read -r rate rss < <(granshear_rate "$N" "$n")
    echo "$N $n granshear $rate $rss" | tee -a "$log"
    if ((shells)); then
      read -r rate rss < <(granshear_rate "$N" "$n" --shells)
      echo "$N $n granshear-shells $rate" | tee -a "$log"
    fi
    for v in "${variants[@]}"; do
      read -r c1 k1 < <(time_peer "$(build_peer "$v" "$N" "$n" "$t1")")
      read -r c2 k2 < <(time_peer "$(build_peer "$v" "$N" "$n" "$t2")")
      rate=$(/usr/bin/python3 -c "print(($k2 - $k1) / max($c2 - $c1, 1e-9))")
      echo "$N $n $v $rate" | tee -a "$log"
    done
  done
done

/usr/bin/python3 - "$log" "$out" <<'PY'
import statistics
import sys
from collections import defaultdict

rates, rss = defaultdict(list), defaultdict(list)
order = []
for line in open(sys.argv[1]):
    f = line.split()
    key = (int(f[0]), float(f[1]))
    if key not in order:
        order.append(key)
    rates[key + (f[2],)].append(float(f[3]))
    if len(f) > 4:
        rss[key].append(float(f[4]))
variants = sorted({k[2] for k in rates} - {"granshear", "granshear-shells"})
shells = any(k[2] == "granshear-shells" for k in rates)
head = ("| N | n sigma^3 | granshear | " + " | ".join(variants) +
        " | fastest peer | granshear / fastest | granshear peak RSS (B/particle) |" +
        (" granshear shells | shells / fastest |" if shells else ""))
lines = [head, "|" + " --- |" * (6 + len(variants) + (2 if shells else 0))]
for N, n in order:
    g = statistics.median(rates[(N, n, "granshear")])
    peers = {v: statistics.median(rates[(N, n, v)]) for v in variants if (N, n, v) in rates}
    best = max(peers, key=peers.get)
    cells = " | ".join(f"{peers[v]:.3g}" for v in variants)
    row = (f"| {N} | {n:g} | {g:.3g} | {cells} | {best} | {g / peers[best]:.2f} | "
           f"{statistics.median(rss[(N, n)]):.0f} |")
    if shells and (N, n, "granshear-shells") in rates:
        gs = statistics.median(rates[(N, n, "granshear-shells")])
        row += f" {gs:.3g} | {gs / peers[best]:.2f} |"
    lines.append(row)
text = "\n".join(lines) + "\n"
print("\nmedians, collisions per CPU second:\n" + text)
if sys.argv[2]:
    open(sys.argv[2], "w").write(text)
PY
