"""Keeps the first N function lines of `callgrind_annotate` output (stdin), with their instruction
counts and shares, for docs/BENCHMARKS.md:  callgrind_annotate OUT | python3 bench/callgrind_top.py 15"""
import re
import sys

count = int(sys.argv[1]) if len(sys.argv) > 1 else 15
lines = sys.stdin.read().splitlines()
total = next((line for line in lines if re.match(r"^\s*[\d,]+ \(100\.0%\)\s+PROGRAM TOTALS", line)), None)
header = next((i for i, line in enumerate(lines) if "file:function" in line), None)
functions = [line.rstrip() for line in lines[header + 2:] if re.match(r"^\s*[\d,]+ ", line)] if header is not None else []
if total:
    print(total.strip())
print("\n".join(functions[:count]))
