#!/usr/bin/env python3
"""Fails when an #include crosses a wall of the layout (docs/ARCHITECTURE.md).

1. core/<m>/internal/ is private to core/<m>/ and its tests, tests/core/<m>/.
2. Dependencies point down: core/planning includes neither core/io nor
   core/render nor core/fleet; core/fleet includes only core/planning; core/io and core/render do not include each other; nothing in
   core/ includes server/, client/ or tests/.
3. core/planning is what a robot embeds: no protobuf, gRPC or YAML headers.
4. client/src/'s headers (client_internal.h) are private to client/src/.

Usage: python3 scripts/check_includes.py [REPO_ROOT]   (exit 1 on a violation)
"""
import os
import re
import subprocess
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]')
PRIVATE = re.compile(r'^core/([a-z_]+)/internal/')
FORBIDDEN = [
    ('core/planning/', re.compile(r'^core/(io|render)/'), 'dependencies point down'),
    ('core/planning/', re.compile(r'^(google/protobuf/|grpc|yaml-cpp/)|\.pb\.h$'),
     'no protobuf, gRPC or YAML in the planning library'),
    ('core/fleet/', re.compile(r'^core/(io|render)/'), 'fleet depends on planning only'),
    ('core/fleet/', re.compile(r'^(google/protobuf/|grpc|yaml-cpp/)|\.pb\.h$'),
     'no protobuf, gRPC or YAML in the fleet library'),
    ('core/planning/', re.compile(r'^core/fleet/'), 'dependencies point down'),
    ('core/io/', re.compile(r'^core/render/'), 'io and render are siblings'),
    ('core/render/', re.compile(r'^core/io/'), 'io and render are siblings'),
    ('core/', re.compile(r'^(server|client|tests)/'), 'core/ is the bottom layer'),
]


def sources(root):
    try:
        out = subprocess.run(['git', 'ls-files', '*.h', '*.cc', '*.hpp', '*.cpp'],
                             cwd=root, check=True, capture_output=True, text=True).stdout
        return out.split()
    except (OSError, subprocess.CalledProcessError):
        found = []
        for d, _, files in os.walk(root):
            for f in files:
                if f.endswith(('.h', '.cc', '.hpp', '.cpp')):
                    found.append(os.path.relpath(os.path.join(d, f), root))
        return found


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..')
    problems = []
    for path in sources(root):
        with open(os.path.join(root, path), encoding='utf-8', errors='replace') as f:
            for number, text in enumerate(f, 1):
                m = INCLUDE.match(text)
                if not m:
                    continue
                inc = m.group(1)
                p = PRIVATE.match(inc)
                if p:
                    owner = p.group(1)
                    if not (path.startswith(f'core/{owner}/') or
                            path.startswith(f'tests/core/{owner}/')):
                        problems.append(f'{path}:{number}: includes {inc}, private to core/{owner}/')
                if (inc.startswith('client/src/') or inc == 'client_internal.h') and \
                        not path.startswith('client/src/'):
                    problems.append(f'{path}:{number}: includes {inc}, private to client/src/')
                for prefix, pattern, why in FORBIDDEN:
                    if path.startswith(prefix) and pattern.search(inc):
                        problems.append(f'{path}:{number}: may not include {inc} ({why})')
    for p in problems:
        print(f'check_includes: {p}', file=sys.stderr)
    if problems:
        print('check_includes: FAILED (docs/ARCHITECTURE.md, "Walls")', file=sys.stderr)
        return 1
    print('check_includes: ok')
    return 0


if __name__ == '__main__':
    sys.exit(main())
