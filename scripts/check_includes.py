#!/usr/bin/env python3
"""Checks the include arrows of docs/dependencies.txt.

A module is a folder, possibly a sub-folder (app/trial); a file belongs to the module of its longest
folder prefix. Every #include of the .cpp/.h files under a module folder must name the module
itself, a module it may include, or a header that no rule covers (the standard library, Eigen, ...);
a header of a third-party engine only from the modules listed for that engine. In a module's
CMakeLists.txt, a target's command may name only the graspcue_* targets of modules the target's
module may include. Prints one line per violation and exits 1 when there is any.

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
# CMake commands whose first argument is the target they configure.
TARGET_COMMANDS = {'add_library', 'add_executable', 'add_dependencies', 'target_link_libraries',
                   'target_include_directories', 'target_compile_definitions',
                   'target_compile_options', 'target_compile_features', 'target_sources',
                   'target_link_options', 'set_target_properties'}
COMMAND = re.compile(r'([A-Za-z_][A-Za-z0-9_]*)\s*\(')


class Rules:
    """The parsed dependencies file."""

    def __init__(self, modules, engines, libraries, headers):
        self.modules = modules      # module -> modules it may include besides itself
        self.engines = engines      # [(engine, include prefixes, modules that may include it)]
        self.libraries = libraries  # CMake target -> module
        self.headers = headers      # generated header -> module it belongs to

    def module_of(self, path):
        """The module a file or included header belongs to: its generated-header line, else the
        module of the longest folder prefix; None outside every module."""
        key = path[:-3] if path.endswith('.h.in') else path
        if key in self.headers:
            return self.headers[key]
        best = None
        for module in self.modules:
            if path.startswith(module + '/') and (best is None or len(module) > len(best)):
                best = module
        return best

    def allowed(self, module):
        return self.modules[module] | {module}


def parse_deps(path):
    modules, engines, libraries, headers = {}, [], {}, {}
    with open(path, encoding='utf-8') as f:
        for number, raw in enumerate(f, 1):
            line = raw.split('#', 1)[0].strip()
            if not line:
                continue
            kind, _, rest = line.partition(' ')
            where = f'{path}:{number}'
            if kind == 'module':
                name, colon, body = rest.partition(':')
                if colon != ':' or not name.strip():
                    raise SystemExit(f'{where}: cannot read "{raw.strip()}"')
                modules[name.strip().rstrip('/')] = set(m.rstrip('/') for m in body.split())
            elif kind in ('engine', 'library', 'header'):
                left, arrow, right = rest.partition('->')
                if kind == 'engine':
                    name, colon, left = left.partition(':')
                    if colon != ':' or not name.strip():
                        raise SystemExit(f'{where}: cannot read "{raw.strip()}"')
                if arrow != '->' or not left.split() or not right.split():
                    raise SystemExit(f'{where}: {kind} line needs "... -> ..."')
                if kind == 'engine':
                    engines.append((name.strip(), left.split(), set(right.split())))
                    continue
                if len(right.split()) != 1:
                    raise SystemExit(f'{where}: a {kind} line names one module after "->"')
                target = libraries if kind == 'library' else headers
                for item in left.split():
                    if item in target:
                        raise SystemExit(f'{where}: {kind} {item} is named twice')
                    target[item] = right.strip()
            else:
                raise SystemExit(f'{where}: cannot read "{raw.strip()}"')
    named = set(libraries.values())
    for module in modules:
        default = 'graspcue_' + module
        if '/' not in module and module not in named and default not in libraries:
            libraries[default] = module
    for module, allowed in modules.items():
        unknown = allowed - modules.keys()
        if unknown:
            raise SystemExit(f'{path}: module {module} names unknown modules {sorted(unknown)}')
    for engine, _, users in engines:
        unknown = users - modules.keys()
        if unknown:
            raise SystemExit(f'{path}: engine {engine} names unknown modules {sorted(unknown)}')
    for kind, table in (('library', libraries), ('header', headers)):
        for item, module in table.items():
            if module not in modules:
                raise SystemExit(f'{path}: {kind} {item} names unknown module {module}')
    return Rules(modules, engines, libraries, headers)


def engine_of(header, engines):
    for name, prefixes, users in engines:
        if any(header.startswith(p) for p in prefixes):
            return name, users
    return None


def check_file(root, rel, rules):
    problems = []
    module = rules.module_of(rel)
    allowed = rules.allowed(module)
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
            owner = rules.module_of(header)
            if owner is not None and owner not in allowed:
                problems.append(f'{where}: module {module} may not include "{header}" (module '
                                f'{owner}); it may include: {" ".join(sorted(allowed))}')
                continue
            engine = engine_of(header, rules.engines)
            if engine and module not in engine[1]:
                problems.append(f'{where}: module {module} may not include {engine[0]}\'s header '
                                f'"{header}"; only {" ".join(sorted(engine[1]))} wrap it')
    return problems


def cmake_commands(text):
    """(command name, offset of its arguments, argument text) of each command of a CMake file
    whose comments have been blanked out."""
    pos = 0
    while True:
        m = COMMAND.search(text, pos)
        if not m:
            return
        depth, i = 1, m.end()
        while i < len(text) and depth:
            depth += {'(': 1, ')': -1}.get(text[i], 0)
            i += 1
        yield m.group(1).lower(), m.end(), text[m.end():i - 1]
        pos = i


def check_cmake(root, folder, rules):
    """A library named in a target's command must belong to a module the target's module may
    include, and a module's CMakeLists.txt configures only its own targets and its sub-modules';
    a name outside a target's command (a foreach list) counts against the folder's module."""
    rel = f'{folder}/CMakeLists.txt'
    path = os.path.join(root, rel)
    if not os.path.exists(path):
        return []
    with open(path, encoding='utf-8') as f:
        text = ''.join(re.sub(r'#.*', lambda c: ' ' * len(c.group()), raw) for raw in f)
    names = '|'.join(re.escape(n) for n in sorted(rules.libraries, key=len, reverse=True))
    library = re.compile(r'(?<![\w.:-])(' + names + r')(?![\w.:-])')
    problems = []
    for command, offset, args in cmake_commands(text):
        subject, subject_module = None, folder
        first = re.match(r'\s*([^\s)]+)', args)
        if command in TARGET_COMMANDS and first and first.group(1) in rules.libraries:
            subject = first.group(1)
            subject_module = rules.libraries[subject]
            if subject_module != folder and not subject_module.startswith(folder + '/'):
                line = text.count('\n', 0, offset + first.start(1)) + 1
                problems.append(f'{rel}:{line}: {rel} may not configure {subject} '
                                f'(module {subject_module})')
        allowed = rules.allowed(subject_module)
        for m in library.finditer(args):
            name = m.group(1)
            if name == subject or rules.libraries[name] in allowed:
                continue
            line = text.count('\n', 0, offset + m.start(1)) + 1
            who = subject or f'module {folder}'
            problems.append(f'{rel}:{line}: {who} (module {subject_module}) may not link {name} '
                            f'(module {rules.libraries[name]}); it may link: '
                            f'{" ".join(sorted(allowed))}')
    return problems


def check_tree(root, deps):
    rules = parse_deps(deps)
    sources = set()
    for module in rules.modules:
        for folder, dirs, names in os.walk(os.path.join(root, module)):
            for name in names:
                if name.endswith(SOURCE_SUFFIXES):
                    rel = os.path.relpath(os.path.join(folder, name), root)
                    sources.add(rel.replace(os.sep, '/'))
    problems = []
    for rel in sorted(sources):
        problems += check_file(root, rel, rules)
    for module in sorted(rules.modules):
        problems += check_cmake(root, module, rules)
    return problems, len(sources)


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
                         '#include <CLI/CLI.hpp>\n#include "app/lib/run_store.h"\n'
                         '#include "app/trial/trial.h"\n#include "app/version.h"\n', 0),
        # app's sub-modules: app/trial sits below app/lib, which sits below the CLI files.
        'app/trial/bad_up.cpp': ('#include "app/trial/observe.h"\n#include "app/lib/run_store.h"\n',
                                 1),
        'app/trial/bad_cli.h': ('#include "app/command.h"\n#include <CLI/CLI.hpp>\n'
                                '#include "app/version.h"\n#include <toml++/toml.hpp>\n', 4),
        'app/lib/bad_cli.cpp': ('#include "app/command.h"\n', 1),
        'app/lib/fine.cpp': ('#include "app/trial/trial.h"\n#include "app/version.h"\n'
                             '#include <toml++/toml.hpp>\n#include "mesh/mesh.h"\n', 0),
        'app/version.h.in': ('#pragma once\n', 0),
        'app/CMakeLists.txt': ('add_library(graspcue_trial STATIC trial/act.cpp)\n'
                               'target_link_libraries(graspcue_trial\n'
                               '  PUBLIC graspcue_core graspcue_vision\n'
                               '  PRIVATE graspcue_app graspcue_warnings)  # graspcue_app\n'
                               'target_link_libraries(graspcue_app PUBLIC graspcue_trial '
                               'graspcue_mesh)\n'
                               'foreach(lib graspcue_render graspcue_physics)\n'
                               '  target_link_libraries(graspcue_app PUBLIC ${lib})\n'
                               'endforeach()\n'
                               'target_link_libraries(graspcue PRIVATE graspcue_app)\n', 1),
        'physics/CMakeLists.txt': ('target_link_libraries(graspcue_core PUBLIC graspcue_physics)\n',
                                   2),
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
    if len(problems) != sum(expected for _, expected in plants.values()):
        print(f'self-test: violations outside the planted files: {problems}')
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
