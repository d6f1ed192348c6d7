#!/usr/bin/env bash
# Seeds the fuzz corpora from the fixtures: tests/fixtures/tiny (valid) and
# tests/fixtures/bad (the bad-input corpus). The transfer target's inputs start with a
# role byte (0 source, 1 target, 2 garment), so each fixture is seeded in every role.
set -euo pipefail
cd "$(dirname "$0")"
mkdir -p corpus/gltf_read corpus/transfer
for file in ../tests/fixtures/tiny/*.glb ../tests/fixtures/bad/*.gl*; do
  name=$(basename "$file")
  cp "$file" "corpus/gltf_read/$name"
  for role in 0 1 2; do
    { printf "\\x0$role"; cat "$file"; } > "corpus/transfer/$role-$name"
  done
done
echo "seeded $(ls corpus/gltf_read | wc -l) + $(ls corpus/transfer | wc -l) inputs"
