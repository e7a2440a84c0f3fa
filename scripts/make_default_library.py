#!/usr/bin/env python3
"""Builds d2m's embedded default motion library, data/motions/cmu-salsa/, from the CMU salsa capture in
../shared/data (subjects 60 lead and 61 follow): one partner of each take (lead and follow in turn, the
follow where the upstream README marks the lead's take as flawed), values rounded to what capture
resolves (rotations to 0.01 degree, positions to 0.1 mm), gzip-compressed, with the manifest that gives
the true 60 fps and CMU's terms beside them.  Usage: scripts/make_default_library.py [SHARED_DATA]"""
import gzip
import os
import re
import shutil
import sys

data = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..', '..', 'shared', 'data')
src = os.path.join(data, 'mocap', 'cmu-salsa')
out = os.path.join(os.path.dirname(__file__), '..', 'data', 'motions', 'cmu-salsa')
flawed_lead = {'06', '07', '10'}  # upstream: head wrong, head wrong at end, tremble at begin
takes = sorted({m.group(1) for f in os.listdir(src) if (m := re.match(r'6[01]_(\d\d)_scaled\.bvh$', f))})
os.makedirs(out, exist_ok=True)
for f in os.listdir(out):
    if f.endswith('.bvh.gz'):
        os.remove(os.path.join(out, f))


def rounded(value, decimals):
    s = f'{float(value):.{decimals}f}'.rstrip('0').rstrip('.')
    return '0' if s in ('-0', '') else s


total = 0
for i, take in enumerate(takes):
    subject = '61' if (i % 2 or take in flawed_lead) else '60'
    name = f'{subject}_{take}_scaled.bvh'
    text = open(os.path.join(src, name)).read()
    head, motion = text.split('MOTION', 1)
    # Which channels are positions: the order of CHANNELS lines in the hierarchy.
    kinds = []
    for m in re.finditer(r'CHANNELS\s+(\d+)\s+([^\n]*)', head):
        kinds += [c.endswith('position') for c in m.group(2).split()[:int(m.group(1))]]
    lines = motion.strip().split('\n')
    body = []
    for line in lines[2:]:
        values = line.split()
        body.append(' '.join(rounded(v, 4 if kinds[k] else 2) for k, v in enumerate(values)))
    compact = head + 'MOTION\n' + lines[0] + '\n' + lines[1] + '\n' + '\n'.join(body) + '\n'
    path = os.path.join(out, name + '.gz')
    with open(path, 'wb') as fh:
        fh.write(gzip.compress(compact.encode(), 9, mtime=0))
    total += os.path.getsize(path)
    print(f'{name}: {len(lines) - 2} frames -> {os.path.getsize(path) / 1024:.0f} KiB')
with open(os.path.join(out, 'd2m-manifest.json'), 'w') as fh:
    fh.write('{"clips": {"6*": {"fps": 60, "style": "salsa"}}}\n')
shutil.copy(os.path.join(data, 'mocap', 'LICENSE_CMU.txt'), os.path.join(out, 'LICENSE_CMU.txt'))
print(f'{len(takes)} clips, {total / 1048576:.2f} MiB -> {out}')
