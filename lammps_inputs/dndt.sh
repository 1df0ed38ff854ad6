#!/usr/bin/env bash
# dN/dt against time from a wedge run's count.txt (paper Fig. 3): least-squares slope of the
# number of grains above the orifice (v_n_hopper) over windows of W seconds, from the
# opening of the orifice (first row of phase 2) to its closing (last row of phase 3).
#
#   dndt.sh RUN_DIR/count.txt [W]     (W default 0.005 s)
#
# Columns out: t_mid (s since opening), t (s since the start of the run), dN/dt (1/s), phase.
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: $0 count.txt [window_s]" >&2; exit 2; }
file="$1"; window="${2:-0.005}"
[ -f "$file" ] || { echo "error: $file does not exist" >&2; exit 1; }
awk -v W="$window" '
    /^#/ { next }
    NF != 5 { printf "error: %s line %d: expected 5 columns (step t n_all n_hopper phase), got %d\n", FILENAME, NR, NF > "/dev/stderr"; bad = 1; exit 1 }
    $5 == 2 || $5 == 3 {
        if (!open) { t0 = $2; open = 1; w0 = $2; n = 0 }
        if ($2 - w0 >= W - 1e-12 && n > 1) { emit(); w0 = $2; n = 0 }
        n++; st += $2; sn += $4; stt += $2 * $2; stn += $2 * $4; ph = $5
    }
    function emit(   slope, tm) {
        slope = (n * stn - st * sn) / (n * stt - st * st)
        tm = st / n
        printf "%9.4f %9.4f %10.0f %d\n", tm - t0, tm, slope, ph
        st = sn = stt = stn = 0
    }
    END {
        if (bad) exit 1
        if (!open) { print "error: no rows with the orifice open (phases 2, 3)" > "/dev/stderr"; exit 1 }
        if (n > 1) emit()
    }
' "$file" | { echo "# t_open_s t_s dN/dt_per_s phase"; cat; }
