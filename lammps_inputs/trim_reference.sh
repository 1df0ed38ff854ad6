#!/usr/bin/env bash
# Copies a finished wedge run into a reference-data folder, trimmed: the rendered deck
# (wedge.in, contact.in, params.in, scene.toml), log.lammps, count.txt, every EVERY-th frame of
# the flow collection (particles and contacts) and the first, middle and last static frames.
#
#   trim_reference.sh RUN_DIR OUT_DIR [EVERY]     (EVERY default 2)
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 RUN_DIR OUT_DIR [EVERY]" >&2; exit 2; }
run="$1"; out="$2"; every="${3:-2}"
for f in wedge.in contact.in params.in scene.toml log.lammps count.txt; do
    [ -f "$run/$f" ] || { echo "error: $run/$f is missing (is the run finished?)" >&2; exit 1; }
done
grep -q "hopper-fit: done at" "$run/log.lammps" || { echo "error: $run/log.lammps has no end line" >&2; exit 1; }
mkdir -p "$out/dumps"
cp "$run"/{wedge.in,contact.in,params.in,scene.toml,log.lammps,count.txt} "$out/"
mapfile -t flow < <(cd "$run/dumps" && ls flow.*.particles.gz | sort)
mapfile -t stat < <(cd "$run/dumps" && ls static.*.particles.gz | sort)
keep=()
for i in "${!flow[@]}"; do
    if [ $((i % every)) -eq 0 ] || [ "$i" -eq $((${#flow[@]} - 1)) ]; then keep+=("${flow[$i]}"); fi
done
n=${#stat[@]}
for i in 0 $((n / 2)) $((n - 1)); do keep+=("${stat[$i]}"); done
for p in $(printf '%s\n' "${keep[@]}" | sort -u); do
    cp "$run/dumps/$p" "$out/dumps/"
    cp "$run/dumps/${p%.particles.gz}.contacts.gz" "$out/dumps/"
done
echo "kept $(ls "$out/dumps" | wc -l) dump files of $(ls "$run/dumps" | wc -l); $(du -sh "$out" | cut -f1) in $out"
