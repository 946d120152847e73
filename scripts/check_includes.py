#!/usr/bin/env python3
"""Checks the include arrows of docs/dependencies.txt.

Every #include of the .cpp/.h files under a module folder must name the module itself, a module it
may include, or a header that no rule covers (the standard library, Eigen, ...); a header of a
third-party engine only from the modules listed for that engine. A module's CMakeLists.txt may name
only the graspcue_* libraries of modules it may include. Prints one line per violation and exits 1
when there is any.

  check_includes.py [--root DIR] [--deps FILE]   check a source tree (default: this repository)
  check_includes.py --self-test                  plant violations in a scratch tree and check that
                                                 exactly those are reported
"""

import argparse
import os
import re
import sys
import tempfile

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
SOURCE_SUFFIXES = ('.cpp', '.cc', '.h', '.hpp', '.inl', '.h.in')


def parse_deps(path):
    modules, engines = {}, []
    with open(path, encoding='utf-8') as f:
        for number, raw in enumerate(f, 1):
            line = raw.split('#', 1)[0].strip()
            if not line:
                continue
            kind, _, rest = line.partition(' ')
            name, colon, body = rest.partition(':')
            if colon != ':' or kind not in ('module', 'engine'):
                raise SystemExit(f'{path}:{number}: cannot read "{raw.strip()}"')
            if kind == 'module':
                modules[name.strip()] = set(body.split())
            else:
                prefixes, arrow, users = body.partition('->')
                if arrow != '->' or not prefixes.split() or not users.split():
                    raise SystemExit(f'{path}:{number}: engine line needs "prefixes -> modules"')
                engines.append((name.strip(), prefixes.split(), set(users.split())))
    for module, allowed in modules.items():
        unknown = allowed - modules.keys()
        if unknown:
            raise SystemExit(f'{path}: module {module} names unknown modules {sorted(unknown)}')
    for engine, _, users in engines:
        unknown = users - modules.keys()
        if unknown:
            raise SystemExit(f'{path}: engine {engine} names unknown modules {sorted(unknown)}')
    return modules, engines


def engine_of(header, engines):
    for name, prefixes, users in engines:
        if any(header.startswith(p) for p in prefixes):
            return name, users
    return None


def check_file(root, rel, module, modules, engines):
    problems = []
    allowed = modules[module] | {module}
    with open(os.path.join(root, rel), encoding='utf-8', errors='replace') as f:
        for number, line in enumerate(f, 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            header = m.group(2)
            where = f'{rel}:{number}'
            if header.startswith('../') or '/../' in header:
                problems.append(f'{where}: "{header}": relative include out of the folder '
                                f'(include other modules as "module/header.h")')
                continue
            first = header.split('/', 1)[0]
            if '/' in header and first in modules and first not in allowed:
                problems.append(f'{where}: module {module} may not include {first}/ ("{header}"); '
                                f'it may include: {" ".join(sorted(allowed))}')
                continue
            engine = engine_of(header, engines)
            if engine and module not in engine[1]:
                problems.append(f'{where}: module {module} may not include {engine[0]}\'s header '
                                f'"{header}"; only {" ".join(sorted(engine[1]))} wrap it')
    return problems


def check_cmake(root, module, modules):
    path = os.path.join(root, module, 'CMakeLists.txt')
    if not os.path.exists(path):
        return []
    problems = []
    allowed = modules[module] | {module}
    names = '|'.join(re.escape(m) for m in modules)
    target = re.compile(r'\bgraspcue_(' + names + r')\b')
    with open(path, encoding='utf-8') as f:
        for number, raw in enumerate(f, 1):
            line = raw.split('#', 1)[0]
            for m in target.finditer(line):
                if m.group(1) not in allowed:
                    problems.append(f'{module}/CMakeLists.txt:{number}: module {module} may not link '
                                    f'graspcue_{m.group(1)}')
    return problems


def check_tree(root, deps):
    modules, engines = parse_deps(deps)
    problems, files = [], 0
    for module in sorted(modules):
        base = os.path.join(root, module)
        for folder, dirs, names in os.walk(base):
            dirs.sort()
            for name in sorted(names):
                if name.endswith(SOURCE_SUFFIXES):
                    rel = os.path.relpath(os.path.join(folder, name), root)
                    problems += check_file(root, rel, module, modules, engines)
                    files += 1
        problems += check_cmake(root, module, modules)
    return problems, files


def self_test(deps):
    plants = {
        # (file, text, expected violations)
        'core/bad_arrow.h': ('#include "vision/features.h"\n', 1),
        'vision/bad_engine.cpp': ('#include <opencv2/core.hpp>\n#include "core/image.h"\n', 1),
        'physics/bad_relative.cpp': ('#include "../render/renderer.h"\n', 1),
        'mesh/CMakeLists.txt': ('target_link_libraries(graspcue_mesh PUBLIC graspcue_core '
                                'graspcue_render)\n', 1),
        'render/bad_bullet.cpp': ('#include <btBulletDynamicsCommon.h>\n', 1),
        'learning/fine.cpp': ('#include <nlopt.h>\n#include <tbb/parallel_for.h>\n'
                              '#include "core/rng.h"\n#include "learning/mixture.h"\n'
                              '// #include "vision/features.h" (a comment, not an include)\n'
                              '#include <vector>\n', 0),
        'app/fine.cpp': ('#include "physics/grasp.h"\n#include "vision/features.h"\n'
                         '#include <CLI/CLI.hpp>\n', 0),
    }
    with tempfile.TemporaryDirectory() as root:
        for rel, (text, _) in plants.items():
            os.makedirs(os.path.join(root, os.path.dirname(rel)), exist_ok=True)
            with open(os.path.join(root, rel), 'w', encoding='utf-8') as f:
                f.write(text)
        problems, _ = check_tree(root, deps)
    failed = False
    for rel, (_, expected) in plants.items():
        found = [p for p in problems if p.startswith(rel + ':')]
        if len(found) != expected:
            print(f'self-test: {rel}: expected {expected} violation(s), got {len(found)}: {found}')
            failed = True
    if failed:
        return 1
    print(f'self-test: the {len(problems)} planted violations were reported, nothing else')
    return 0


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--root', default=os.path.dirname(here))
    parser.add_argument('--deps', default=None)
    parser.add_argument('--self-test', action='store_true')
    args = parser.parse_args()
    deps = args.deps or os.path.join(args.root, 'docs', 'dependencies.txt')
    if args.self_test:
        return self_test(deps)
    problems, files = check_tree(args.root, deps)
    for p in problems:
        print(p)
    if problems:
        print(f'check_includes: {len(problems)} include(s) break docs/dependencies.txt',
              file=sys.stderr)
        return 1
    print(f'check_includes: {files} files follow docs/dependencies.txt')
    return 0


if __name__ == '__main__':
    sys.exit(main())
