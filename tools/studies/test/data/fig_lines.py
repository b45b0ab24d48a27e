#!/usr/bin/env python3
"""Prints the XData/YData of every named line of MATLAB .fig files (MAT v5; no scipy needed).

How umh2019_mode4_pdr.csv was made: `python3 fig_lines.py CV2XMode4_*_PDR.fig` on the fig/ folder of
github.com/msepulcre/C-V2X (commit 71d4c25f2792), keeping the lines named "PDR Simulation".
"""
import struct
import sys
import zlib

NUM = {1: 'b', 2: 'B', 3: 'h', 4: 'H', 5: 'i', 6: 'I', 7: 'f', 9: 'd', 12: 'q', 13: 'Q', 16: 'B', 17: 'H', 18: 'I'}

def elements(buf, pos, end):
    while pos + 8 <= end:
        t, n = struct.unpack_from('<II', buf, pos)
        if t >> 16:  # small element
            n, t = t >> 16, t & 0xFFFF
            yield t, buf[pos + 4:pos + 4 + n]
            pos += 8
        else:
            yield t, buf[pos + 8:pos + 8 + n]
            pos += 8 + n
            if t != 15:
                pos += (-n) % 8

def nums(t, data):
    c = NUM[t]
    k = struct.calcsize(c)
    return list(struct.unpack('<%d%s' % (len(data) // k, c), data[:len(data) // k * k]))

def matrix(data):
    els = list(elements(data, 0, len(data)))
    if not els:
        return "", None
    flags = nums(els[0][0], els[0][1])
    cls = flags[0] & 0xFF
    dims = nums(els[1][0], els[1][1])
    name = els[2][1].decode('latin1')
    rest = els[3:]
    count = 1
    for d in dims:
        count *= d
    if cls == 1:  # cell
        return name, [matrix(d)[1] for t, d in rest]
    if cls in (2, 3):  # struct / object
        if cls == 3:
            rest = rest[1:]
        flen = nums(rest[0][0], rest[0][1])[0]
        raw = rest[1][1]
        fields = [raw[i:i + flen].split(b'\0')[0].decode() for i in range(0, len(raw), flen)]
        vals = [matrix(d)[1] for t, d in rest[2:]]
        out = []
        for e in range(count):
            out.append({f: vals[e * len(fields) + j] for j, f in enumerate(fields)})
        return name, out
    if cls == 4:  # char
        t, d = rest[0] if rest else (2, b'')
        v = nums(t, d) if d else []
        return name, ''.join(chr(x) for x in v)
    if cls == 5:
        return name, None
    if cls in range(6, 16):
        if not rest:
            return name, []
        return name, nums(rest[0][0], rest[0][1])
    return name, None

def read(path):
    buf = open(path, 'rb').read()
    out = {}
    for t, d in elements(buf, 128, len(buf)):
        if t == 15:
            d = zlib.decompress(d)
            for t2, d2 in elements(d, 0, len(d)):
                if t2 == 14:
                    n, v = matrix(d2)
                    out[n] = v
        elif t == 14:
            n, v = matrix(d)
            out[n] = v
    return out

def lines(node, found):
    if isinstance(node, list):
        for x in node:
            lines(x, found)
    elif isinstance(node, dict):
        if node.get('type') in ('line', 'graph2d.lineseries') and isinstance(node.get('properties'), list):
            p = node['properties'][0]
            found.append((p.get('DisplayName', ''), p.get('XData'), p.get('YData')))
        for v in node.values():
            lines(v, found)

if __name__ == '__main__':
    for path in sys.argv[1:]:
        found = []
        lines(read(path), found)
        print('#', path)
        for name, x, y in found:
            print(repr(name), x, y)
