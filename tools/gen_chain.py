#!/usr/bin/env python3
"""Writes a diagram of N math.gain blocks in a chain (c -> g0 -> g1 -> ... -> g{N-1}), the same
diagram bench/scan.cpp's BM_CompileChain builds in memory, as a file for `plcrt check`.

  python3 tools/gen_chain.py 100000 > /tmp/chain100k.yaml

The output depends on N alone, so a measurement can be repeated on the same bytes.
"""
import sys


def main() -> int:
    if len(sys.argv) != 2 or not sys.argv[1].isdigit() or int(sys.argv[1]) < 1:
        sys.stderr.write("usage: gen_chain.py N  (N >= 1 gain blocks)\n")
        return 2
    n = int(sys.argv[1])
    out = sys.stdout
    out.write("plcrt: 1\n")
    out.write(f"name: chain_{n}\n")
    out.write("period: 1 ms\n")
    out.write("blocks:\n")
    out.write("  c: {type: math.constant, value: 1}\n")
    prev = "c"
    for i in range(n):
        out.write(f"  g{i}: {{type: math.gain, k: 1.0000001, in: {prev}.y}}\n")
        prev = f"g{i}"
    return 0


if __name__ == "__main__":
    sys.exit(main())
