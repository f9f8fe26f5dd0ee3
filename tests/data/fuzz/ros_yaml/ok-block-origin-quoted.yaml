# A plain (P2) image, negated, with its own thresholds and a block-style origin.
---
image: "tiny_plain.pgm"
mode: trinary
resolution: 0.5   # metres per pixel
origin:
  - 0.0
  - 0.0
  - 0
negate: 1
occupied_thresh: 0.7
free_thresh: 0.3
