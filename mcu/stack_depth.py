#!/usr/bin/python3
"""Worst stack depth of the image from GCC's -fstack-usage (.su) and
-fcallgraph-info=su (.ci) files.

usage: stack_depth.py OBJ_DIR ROOT_FUNCTION...
Prints the largest single frame (per function) and the deepest call chain from each
root (sum of the frames along the chain). Library functions (newlib's libm/libc,
libgcc) were built without these flags: they count 0 and are listed. Exits 1 on
recursion or a dynamic (alloca/VLA) frame, whose depth cannot be bounded this way.
"""
import glob
import os
import re
import sys

NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
BYTES = re.compile(r'\\n(\d+) bytes \((static|dynamic[^)]*)\)')


def bare(title):
    return title.split(':', 1)[1] if ':' in title and '.cpp:' in title else title


def main():
    obj_dir, roots = sys.argv[1], sys.argv[2:]
    frame, kind, label, calls = {}, {}, {}, {}
    for ci in glob.glob(os.path.join(obj_dir, '*.ci')):
        unit = os.path.basename(ci)
        for line in open(ci):
            m = NODE.search(line)
            if m:
                b = BYTES.search(m.group(2))
                if b:  # a function defined in this unit
                    frame[m.group(1)] = int(b.group(1))
                    kind[m.group(1)] = b.group(2)
                    label[m.group(1)] = m.group(2).split('\\n')[0]
                continue
            m = EDGE.search(line)
            if m:
                calls.setdefault(m.group(1), set()).add(m.group(2))
    by_bare = {}
    for t in frame:
        by_bare.setdefault(bare(t), t)

    def resolve(t):
        if t in frame:
            return t
        # A complete-object constructor/destructor (C1/D1) is an alias of the base one (C2/D2).
        for name in (t, re.sub(r'([CD])1E', r'\g<1>2E', t)):
            if name in frame:
                return name
            if bare(name) in by_bare:
                return by_bare[bare(name)]
        return None

    external, problems, memo = set(), [], {}

    def depth(t, stack):
        if t in memo:
            return memo[t]
        if t in stack:
            problems.append('recursion through ' + label.get(t, t))
            return 0, [t]
        best, best_path = 0, []
        for c in calls.get(t, ()):
            r = resolve(c)
            if r is None:
                external.add(c)
                continue
            d, p = depth(r, stack | {t})
            if d > best:
                best, best_path = d, p
        memo[t] = (frame[t] + best, [t] + best_path)
        return memo[t]

    for t, k in kind.items():
        if k != 'static':
            problems.append('%s frame in %s' % (k, label[t]))
    worst_t = max(frame, key=frame.get)
    print('mcu: worst single frame (-fstack-usage, per function): %d bytes in %s'
          % (frame[worst_t], label[worst_t]))
    worst = 0
    handlers = 0
    for root in roots:
        r = resolve(root)
        if r is None:
            problems.append('root %s not found' % root)
            continue
        d, path = depth(r, frozenset())
        if 'Handler' in root:
            handlers = max(handlers, d + 104)  # exception entry pushes up to 26 words (FPU context)
        else:
            worst = max(worst, d)
        print('mcu: deepest call chain from %s: %d bytes: %s' % (
            root, d, ' > '.join('%s(%d)' % (re.sub(r'\(.*', '', label[p]).split(' ')[-1], frame[p])
                                for p in path)))
    print('mcu: worst stack depth: %d bytes (deepest call chain %d + an interrupt on top of it %d, '
          'its 104-byte FPU exception frame included)' % (worst + handlers, worst, handlers))
    print('mcu: not counted (library, no stack data): ' + ' '.join(sorted(bare(e) for e in external)))
    for p in sorted(set(problems)):
        print('mcu: FAILED: ' + p)
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
