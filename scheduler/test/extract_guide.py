#!/usr/bin/env python3
"""Builds docs/extending.md's example: every ```cpp file=PATH block is written to OUT/PATH, and each
```cpp registration=PATH block's line is added to a copy of PATH at OUT/PATH (inside the table the
guide names, before its closing '};'), with the include of the example's header. Fails when the
guide and the code it patches no longer fit together (no table, no block)."""
import os
import re
import sys

guide, source_dir, out = sys.argv[1:4]
text = open(guide, encoding="utf-8").read()
blocks = re.findall(r"```cpp (file|registration)=(\S+)\n(.*?)```", text, re.S)
files = [(p, body) for kind, p, body in blocks if kind == "file"]
registrations = [(p, body) for kind, p, body in blocks if kind == "registration"]
if not files or not registrations:
    sys.exit(f"{guide}: expected ```cpp file=... and ```cpp registration=... blocks")
for path, body in files:
    dest = os.path.join(out, path)
    os.makedirs(os.path.dirname(dest), exist_ok=True)
    open(dest, "w", encoding="utf-8").write(body)
headers = [p for p, _ in files if p.endswith(".h")]
for path, line in registrations:
    code = open(os.path.join(source_dir, path), encoding="utf-8").read()
    table = code.find("constexpr std::array kSchedulers{")
    end = code.find("\n};", table)
    if table < 0 or end < 0:
        sys.exit(f"{path}: no 'constexpr std::array kSchedulers{{ ... }};' table for the guide's registration line")
    code = code[:end] + "\n" + line.rstrip("\n") + code[end:]
    include = "".join(f'#include "{h}"\n' for h in headers)
    first = code.find("#include")
    code = code[:first] + include + code[first:]
    dest = os.path.join(out, path)
    os.makedirs(os.path.dirname(dest), exist_ok=True)
    open(dest, "w", encoding="utf-8").write(code)
