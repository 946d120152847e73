#!/usr/bin/env python3
"""Fails when a file of the repository cites the design notes kept outside it.

The project's design facts live in docs/; a comment or a doc that cites the outside notes by file
name sends a reader to a file that a clone of this repository does not have. Prints one line per
citation and exits 1 when there is any. --self-test plants citations in a scratch tree and checks
that exactly those are found.
"""

import argparse
import os
import sys
import tempfile

# Spelled in two pieces so that this file does not cite it.
CITED = 'DESIGN' + '.md'

SKIP_DIRS = {'.git', 'build'}

def scan(root):
    found = []
    for folder, dirs, names in os.walk(root):
        dirs[:] = sorted(d for d in dirs
                         if not (folder == root and (d in SKIP_DIRS or d.startswith('build'))))
        for name in sorted(names):
            path = os.path.join(folder, name)
            rel = os.path.relpath(path, root).replace(os.sep, '/')
            try:
                with open(path, encoding='utf-8') as f:
                    lines = f.readlines()
            except (UnicodeDecodeError, OSError):
                continue  # binary files (images, meshes)
            for number, line in enumerate(lines, 1):
                if CITED in line:
                    found.append(f'{rel}:{number}: {line.strip()}')
    return found


def self_test():
    plants = {
        'core/a.h': f'// See {CITED} section 6.\n',
        'docs/b.md': f'As {CITED} measured, ...\n',
        'scripts/c.sh': f'# ({CITED} section 10)\n',
        'vision/fine.h': '// See docs/features.md.\n',
    }
    with tempfile.TemporaryDirectory() as root:
        for rel, text in plants.items():
            os.makedirs(os.path.join(root, os.path.dirname(rel)), exist_ok=True)
            with open(os.path.join(root, rel), 'w', encoding='utf-8') as f:
                f.write(text)
        found = sorted(p.split(':', 1)[0] for p in scan(root))
    expected = ['core/a.h', 'docs/b.md', 'scripts/c.sh']
    if found != expected:
        print(f'self-test: expected citations in {expected}, found {found}')
        return 1
    print(f'self-test: the {len(expected)} planted citations were found, the clean file passed')
    return 0


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--root', default=os.path.dirname(here))
    parser.add_argument('--self-test', action='store_true')
    args = parser.parse_args()
    if args.self_test:
        return self_test()
    found = scan(args.root)
    for line in found:
        print(line)
    if found:
        print(f'check_citations: {len(found)} citation(s) of the outside design notes; cite the '
              f'doc in docs/ that holds the fact', file=sys.stderr)
        return 1
    print('check_citations: no file cites the outside design notes')
    return 0


if __name__ == '__main__':
    sys.exit(main())
