#!/bin/sh
# Regenerates the sample Brazilian Portuguese utterances in assets/utterances/ with espeak-ng and
# the espeak-phones tool (../shared/tools/espeak-phones): NAME.wav (16 kHz mono 16-bit PCM),
# NAME.tsv and NAME.TextGrid (the synthesizer's own phoneme timings, exact for the audio), and
# sentences.tsv.
#
#   apt-get install -y espeak-ng libespeak-ng-dev sox gcc
#   sh assets/tools/make-utterances.sh [PATH/TO/espeak-phones-source-dir]
#
# espeak-phones writes 22050 Hz audio; sox resamples it to 16 kHz (-D: no dither, so the bytes
# are repeatable). Resampling does not move the phone boundaries, so the timings stay exact.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
src=${1:-"$repo/../shared/tools/espeak-phones"}
out="$repo/assets/utterances"
voice=pt-br
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

gcc -O2 -Wall -o "$work/espeak_phones" "$src/espeak_phones.c" -lespeak-ng

mkdir -p "$out"
printf 'name\tsentence\n' > "$work/sentences.tsv"
while IFS='	' read -r name sentence; do
    [ -n "$name" ] || continue
    "$work/espeak_phones" -v "$voice" -o "$work/$name" "$sentence" >&2
    sox -D "$work/$name.wav" -r 16000 -c 1 -b 16 "$work/$name.16k.wav"
    mv "$work/$name.16k.wav" "$out/$name.wav"
    mv "$work/$name.tsv" "$out/$name.tsv"
    mv "$work/$name.TextGrid" "$out/$name.TextGrid"
    printf '%s\t%s\n' "$name" "$sentence" >> "$work/sentences.tsv"
done <<'LIST'
ptbr-visemes	Zé, você quer um bonito ninho de maçã? A vovó rica e a filha já pedem tudo.
ptbr-bomdia	Bom dia! Tudo bem com você?
ptbr-carro	O carro caro chegou cedo.
ptbr-bolo	Minha mãe faz um bolo gostoso.
LIST
mv "$work/sentences.tsv" "$out/sentences.tsv"
echo "wrote $(ls "$out" | wc -l) files to $out ($(espeak-ng --version | head -n 1))" >&2
