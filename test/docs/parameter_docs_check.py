#!/usr/bin/python3
"""Each parameter documented once, and everywhere the same.

The code is the source: the names every node reads (`param(...)` / `getParam(...)` calls,
the orientation filters' `visit()` lists, the virtual board's options table) and their
defaults (the literal in the call, or the initializer of the struct member it reads
into). Against it the test checks
- the package README's parameter table: every parameter has a row, with the same default,
  and no row names a parameter the node does not read;
- the node's config/*.yaml: every key is a parameter of that node, has a comment, and the
  comment's "Default X" (or, without one, the value itself) equals the code's default;
- cfg/Orientation.cfg: the same filter parameters as the visit() lists, the same
  defaults, and each parameter's "[filters]" list equal to the filters whose visit()
  reaches it; the README's filter table gives the same filters.

Run by `make test` (rosunit, no ROS graph), or directly:
/usr/bin/python3 test/docs/parameter_docs_check.py (with the devel space sourced, so that
virtual_board_capture is found)."""
import glob
import math
import os
import re
import shutil
import subprocess
import sys
import unittest

ROOT = os.path.realpath(os.path.join(os.path.dirname(os.path.realpath(__file__)), '..', '..'))

# Which code, README table and YAML belong to each node. `readme_heading` is the heading
# (or a line) after which the node's first parameter table stands.
NODES = [
    dict(name='board_driver_node', code=['imu_board_driver/src/board_driver_ros.cpp'],
         headers=['imu_board_driver/include', 'imu_board_driver/src'],
         readme='imu_board_driver/README.md', readme_heading='## Driver node',
         yaml='config/board.yaml'),
    dict(name='virtual_board', options_table='imu_board_driver/src/sim/sim_options.cpp',
         readme='imu_board_driver/README.md', readme_heading='### Parameters of `virtual_board`'),
    dict(name='gps_nmea_bridge_node', code=['gps_nmea_bridge/src/gps_bridge_ros.cpp'],
         headers=['gps_nmea_bridge/include', 'gps_nmea_bridge/src'],
         readme='gps_nmea_bridge/README.md', readme_heading='## Node: gps_nmea_bridge_node',
         yaml='config/gps.yaml'),
    dict(name='baro_altitude_node', code=['baro_altitude/src/baro_altitude_ros.cpp'],
         headers=['baro_altitude/include', 'baro_altitude/src'],
         readme='baro_altitude/README.md', readme_heading='## Parameters',
         yaml='config/altitude.yaml'),
    dict(name='ahrs_node', code=['imu_fusion/src/ahrs_ros.cpp'],
         headers=['imu_fusion/include/imu_fusion/orientation', 'imu_fusion/src'],
         readme='imu_fusion/README.md', readme_heading='## AHRS node',
         yaml='config/fusion.yaml', filters=True),
    dict(name='navigation_node', code=['imu_fusion/src/navigation_ros.cpp'],
         headers=['imu_fusion/include/imu_fusion/navigation', 'imu_fusion/src'],
         readme='imu_fusion/README.md', readme_heading='### Node `navigation_node`',
         yaml='config/navigation.yaml'),
    dict(name='imu_stack', code=['imu_stack/src/imu_stack_main.cpp'], headers=[],
         readme='imu_stack/README.md', readme_heading='## Parameters'),
    dict(name='ground_station_node', code=['ground_station/src/ground_station_ros.cpp'],
         headers=['ground_station/include', 'ground_station/src'],
         readme='ground_station/README.md', readme_heading='## Parameters'),
]

# Filters and the Params struct whose visit() lists their parameters.
FILTER_STRUCTS = {'decoupled': 'DecoupledParams', 'mahony': 'MahonyParams',
                  'madgwick': 'MadgwickParams', 'complementary': 'ComplementaryParams',
                  'kalman': 'KalmanAngleParams'}

UNSET = object()      # a parameter without a default (required, or "unset")
UNKNOWN = object()    # a default the code gives in code, not as a literal (getParam + fallback)
UNREADABLE = object() # a param() default this test failed to read: the test must be taught


def read(rel):
    with open(os.path.join(ROOT, rel), encoding='utf-8') as f:
        return f.read()


def strip_comments(code):
    code = re.sub(r'/\*.*?\*/', ' ', code, flags=re.S)
    return re.sub(r'//[^\n]*', '', code)


# ---------------------------------------------------------------------------------------
# Values: one normal form for C++ literals, README cells and YAML values.

def normalise(text):
    """A comparable value: float, bool, str or tuple; UNKNOWN when it cannot be read."""
    if text is UNSET or text is UNKNOWN:
        return text
    t = str(text).strip()
    t = re.sub(r'^S\((.*)\)$', r'\1', t)             # S(0.1) in the portable cores
    t = re.sub(r'^(?:std::string|Scalar|double|float)\((.*)\)$', r'\1', t)
    t = t.strip('`').strip()
    if t in ('unset', '—', '-') or t.startswith('required'):
        return UNSET
    # NaN as "not set" (a parameter whose absence means something): the README's "unset".
    if t in ('NAN', 'std::numeric_limits<double>::quiet_NaN()', 'std::nan("")'):
        return UNSET
    if t.startswith('[') and t.endswith(']') or t.startswith('{') and t.endswith('}'):
        inner = t[1:-1].strip()
        return tuple(normalise(x) for x in inner.split(',')) if inner else ()
    if t.lower() in ('true', 'false'):
        return t.lower() == 'true'
    if len(t) >= 2 and t[0] == t[-1] and t[0] in '"\'':
        return t[1:-1]
    num = re.sub(r'(?<=\d)[fFuUlL]+$', '', t)
    try:
        return float(num)
    except ValueError:
        pass
    if re.match(r'^[A-Za-z_./~\-][\w./~\-]*$', t):     # a bare word: a string (YAML, README)
        return t
    return UNKNOWN


def same(a, b):
    if a is UNKNOWN or b is UNKNOWN or a is UNREADABLE or b is UNREADABLE:
        return True                                        # (UNREADABLE is reported apart)
    if isinstance(a, float) and isinstance(b, float):
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
    if isinstance(a, bool) and isinstance(b, float):   # 0/1 for a bool
        return float(a) == b
    if isinstance(b, bool) and isinstance(a, float):
        return float(b) == a
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b


def show(v):
    return 'unset' if v is UNSET else '?' if v is UNKNOWN else repr(v)


# ---------------------------------------------------------------------------------------
# The code.

DECL = re.compile(r'(?:^|(?<=[;{}]))\s*(?:static\s+)?(?:constexpr\s+)?(?:const\s+)?'
                  r'[A-Za-z_][\w:<>]*\s+(\w+)\s*(?:=\s*([^;{}]+?)|\{([^{};]*)\})\s*;', re.M)


def file_initializers(path):
    """field or variable name -> set of initializer texts in one file."""
    found = {}
    with open(path, encoding='utf-8') as f:
        code = strip_comments(f.read())
    for m in re.finditer(r'(?:^|(?<=[;{}]))\s*std::string\s+(\w+)\s*;', code, re.M):
        found.setdefault(m.group(1), set()).add('""')
    for m in DECL.finditer(code):
        if m.group(2) is None:
            found.setdefault(m.group(1), set()).add('{' + m.group(3) + '}')
            continue
        # std::string a = "x", b = "y";: one initializer per declarator
        parts = split_args(m.group(2))
        found.setdefault(m.group(1), set()).add(parts[0])
        for extra in parts[1:]:
            em = re.match(r'^(\w+)\s*=\s*(.+)$', extra)
            if em:
                found.setdefault(em.group(1), set()).add(em.group(2).strip())
    return found


def include_levels(code_files):
    """Files in include order: the code files, then the repository headers they include,
    then those headers' includes, and so on (a list of levels)."""
    def local(inc, base):
        pkg = inc.split('/')[0]
        for cand in (os.path.join(ROOT, pkg, 'include', inc), os.path.join(os.path.dirname(base), inc),
                     os.path.join(ROOT, pkg, 'src', os.path.basename(inc))):
            if os.path.isfile(cand):
                return os.path.realpath(cand)
        return None
    level = [os.path.realpath(os.path.join(ROOT, f)) for f in code_files]
    seen, levels = set(level), []
    while level:
        levels.append(level)
        nxt = []
        for path in level:
            with open(path, encoding='utf-8') as f:
                for inc in re.findall(r'#include\s+"([^"]+)"', f.read()):
                    h = local(inc, path)
                    if h and h not in seen:
                        seen.add(h)
                        nxt.append(h)
        level = nxt
    return levels


def initializer_lookup(code_files):
    """name -> the initializers of the nearest include level that declares it."""
    table = {}
    for level in include_levels(code_files):
        found = {}
        for path in level:
            for name, inits in file_initializers(path).items():
                found.setdefault(name, set()).update(inits)
        for name, inits in found.items():
            table.setdefault(name, inits)
    return table


def resolve_default(expr, inits, depth=0):
    """The value of a default argument: a literal, a member/variable/constant's
    initializer, Type(x) of either, Vec3(a, b, c) or Vec3::Zero()."""
    expr = expr.strip()
    if depth > 4:
        return UNKNOWN
    if re.match(r'^\w*Vec3::Zero\(\)$', expr):
        return (0.0, 0.0, 0.0)
    m = re.match(r'^(?:[\w:]*Vec3|Eigen::Vector3d)\((.*)\)$', expr)
    if m:
        return tuple(resolve_default(a, inits, depth + 1) for a in split_args(m.group(1)))
    m = re.match(r'^(?:S|Scalar|T|double|float|int|std::string)\((.*)\)$', expr)
    if m:
        return resolve_default(m.group(1), inits, depth + 1)
    m = re.match(r'^(?:[\w:]+(?:\.|::))*([A-Za-z_]\w*)$', expr)   # params_.port, isa::kSea..., with_gps
    if not m or expr in ('true', 'false'):
        return normalise(expr)
    values = {resolve_default(i, inits, depth + 1) if i != expr else UNKNOWN
              for i in inits.get(m.group(1), ())}
    values = {v if not isinstance(v, tuple) else ('tuple',) + v for v in values}
    if len(values) == 1:
        v = values.pop()
        return v[1:] if isinstance(v, tuple) else v
    return UNKNOWN


def split_args(text):
    """Top-level comma split of a call's argument list."""
    args, depth, cur = [], 0, ''
    for ch in text:
        if ch in '([{<':
            depth += 1
        elif ch in ')]}>':
            depth -= 1
        if ch == ',' and depth == 0:
            args.append(cur.strip())
            cur = ''
        else:
            cur += ch
    if cur.strip():
        args.append(cur.strip())
    return args


def call_args(code, start):
    """The argument text of the call whose '(' is at code[start]."""
    depth = 0
    for i in range(start, len(code)):
        if code[i] == '(':
            depth += 1
        elif code[i] == ')':
            depth -= 1
            if depth == 0:
                return code[start + 1:i]
    return ''


def code_parameters(node):
    """name -> default read by the node's code (private parameters only)."""
    inits = initializer_lookup(node['code'])
    params = {}
    for rel in node['code']:
        code = strip_comments(read(rel))
        for m in re.finditer(r'\b(pnh_?|nh_?)?\.?(param|getParam|paramVec3)\s*(<[^>(]*>)?\s*\(', code):
            handle, fn = m.group(1), m.group(2)
            args = split_args(call_args(code, m.end() - 1))
            if handle is None and fn == 'getParam':
                continue                                   # another object's getParam
            if handle is None and fn == 'param':          # param(pnh, "name", field) helper
                if len(args) == 3 and args[0].startswith('pnh'):
                    args = args[1:] + [args[2]]
                else:
                    continue
            if fn == 'paramVec3':
                args = args[1:]
            if handle in ('nh', 'nh_'):
                continue                                   # a global name (ahrs/declination)
            if not args or not re.match(r'^"[^"]*"$', args[0]):
                continue                                   # a name built at run time
            name = args[0].strip('"')
            if fn == 'getParam':
                params.setdefault(name, UNKNOWN)       # its fallback is code, not a literal
            elif fn == 'paramVec3':
                params[name] = resolve_default(args[1], inits)
            elif len(args) >= 3:
                params[name] = resolve_default(args[2], inits)
            if fn != 'getParam' and params[name] is UNKNOWN:
                params[name] = UNREADABLE
    return params


def struct_bodies(code):
    """struct name -> body text (balanced braces)."""
    out = {}
    for m in re.finditer(r'\bstruct\s+(\w+)\s*\{', code):
        depth, i = 0, m.end() - 1
        for j in range(i, len(code)):
            depth += {'{': 1, '}': -1}.get(code[j], 0)
            if depth == 0:
                out[m.group(1)] = code[i + 1:j]
                break
    return out


def filter_parameters():
    """(name -> default, name -> set of filters) from the orientation headers' visit()."""
    code = ''.join(strip_comments(read(os.path.relpath(p, ROOT))) for p in
                   sorted(glob.glob(os.path.join(ROOT, 'imu_fusion/include/imu_fusion/orientation/**/*.h'),
                                 recursive=True)))
    structs = struct_bodies(code)

    def visit(struct, seen=()):
        body = structs.get(struct)
        if body is None or struct in seen:
            raise AssertionError('orientation: no struct %s with a visit()' % struct)
        fields = {m.group(1): m.group(2) if m.group(2) is not None else m.group(3) for m in
                  re.finditer(r'\b(?:S|Scalar|bool|int|double|float)\s+(\w+)\s*(?:=\s*([^;]+)|\{([^{};]*)\});', body)}
        members = {m.group(2): m.group(1) for m in
                   re.finditer(r'\b(\w+)<S>\s+(\w+)\s*;', body)}
        vm = re.search(r'void\s+visit\s*\(\s*V\s*&&\s*v\s*\)\s*\{(.*?)\n\s*\}', body, re.S)
        if not vm:
            raise AssertionError('orientation: %s has no visit()' % struct)
        result = {}
        for c in re.finditer(r'\bv\(\s*"(\w+)"\s*,\s*(\w+)|\b(\w+)\.visit\(\s*v\s*\)', vm.group(1)):
            if c.group(1):
                if c.group(2) not in fields:
                    raise AssertionError('orientation: cannot read the default of %s (%s::%s)'
                                         % (c.group(1), struct, c.group(2)))
                result[c.group(1)] = normalise(fields[c.group(2)])
            else:
                result.update(visit(members[c.group(3)], seen + (struct,)))
        return result

    defaults, applies = {}, {}
    for flt, struct in FILTER_STRUCTS.items():
        for name, d in visit(struct).items():
            if name in defaults and not same(defaults[name], d):
                raise AssertionError('%s: two defaults in the cores (%s, %s)' % (name, defaults[name], d))
            defaults[name] = d
            applies.setdefault(name, set()).add(flt)
    return defaults, applies


def options_table_parameters(rel):
    """The virtual board's names (its options table) and defaults (`virtual_board_capture
    --help` when the program is built, else unknown)."""
    names = re.findall(r'\{"(\w+)",\s*"[^"]*",\s*"', read(rel))
    defaults = {n: UNKNOWN for n in names}
    exe = shutil.which('virtual_board_capture')
    if exe is None:
        for prefix in os.environ.get('CMAKE_PREFIX_PATH', '').split(':'):
            cand = os.path.join(prefix, 'lib', 'imu_board_driver', 'virtual_board_capture')
            if os.access(cand, os.X_OK):
                exe = cand
                break
    if exe is None:
        return {n: UNREADABLE for n in names}              # defaults come from the program
    if exe:
        out = subprocess.run([exe, '--help'], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             text=True, timeout=30).stdout
        for line in out.split('\n'):
            m = re.match(r'^\s+--(\w+)\s.*\(default ?(.*)\)\s*$', line)
            if m and m.group(1) in defaults:
                defaults[m.group(1)] = normalise(m.group(2).strip() or '""')
    return defaults


# ---------------------------------------------------------------------------------------
# The README.

def table_after(text, heading, skip=0):
    """Rows (list of cells) of the first parameter table after `heading`, `skip` tables
    skipped; None when there is none before the next heading of the same level."""
    i = text.find(heading)
    if i < 0:
        return None
    level = re.match(r'^(#+)', heading)
    rest = text[i + len(heading):]
    if level:
        nxt = re.search(r'^#{1,%d} ' % len(level.group(1)), rest, re.M)
        if nxt:
            rest = rest[:nxt.start()]
    tables, cur = [], []
    for line in rest.split('\n'):
        if line.startswith('|'):
            cur.append([c.strip() for c in split_cells(line)])
        elif cur:
            tables.append(cur)
            cur = []
    if cur:
        tables.append(cur)
    tables = [t for t in tables if t and t[0] and t[0][0].lower() in ('parameter', 'key')]
    return tables[skip] if len(tables) > skip else None


def split_cells(line):
    """Cells of a markdown row; a '|' inside backticks does not split."""
    cells, cur, code = [], '', False
    body = line.strip()[1:-1] if line.strip().endswith('|') else line.strip()[1:]
    body = body.replace('\\|', '\x00')                  # an escaped \| is text
    for ch in body:
        if ch == '`':
            code = not code
        if ch == '|' and not code:
            cells.append(cur)
            cur = ''
        else:
            cur += ch
    cells.append(cur)
    return [c.replace('\x00', '|') for c in cells]


def readme_rows(rows):
    """name -> (default cell value, row) from a parameter table; rows naming several
    parameters (`a`, `b` | 1, 2) give each its own default."""
    header = [h.lower() for h in rows[0]]
    di = header.index('default') if 'default' in header else None
    out = {}
    for row in rows[2:]:
        names = [n.lstrip('~') for n in re.findall(r'`([^`]+)`', row[0])]
        names = [n for n in names if re.match(r'^[\w/<>]+$', n)]
        if not names:
            continue
        cell = row[di] if di is not None and di < len(row) else ''
        values = [cell]
        if len(names) > 1:
            parts = [p for p in re.split(r',\s*(?![^\[]*\])', cell)]
            values = parts if len(parts) == len(names) else [cell] * len(names)
        for n, v in zip(names, values):
            out[n] = (readme_value(v), row)
    return out


def readme_value(cell):
    c = cell.strip()
    m = re.match(r'^`([^`]*)`', c)
    if m:
        return normalise(m.group(1) if m.group(1) != '""' else '""')
    first = re.split(r'\s+(?=\(|;|:)', c)[0].strip().rstrip('.,;')
    if first in ('core default',):
        return UNKNOWN
    return normalise(first)


# ---------------------------------------------------------------------------------------
# The YAML.

def yaml_entries(rel):
    """key -> (value text, comment text) of the top-level keys, comments inline or in the
    block right above."""
    out, block = {}, []
    for line in read(rel).split('\n'):
        if line.startswith('#'):
            block.append(line.lstrip('# '))
            continue
        m = re.match(r'^([A-Za-z_]\w*):\s*(.*)$', line)
        if m:
            value, comment = m.group(2), ''
            cm = re.search(r'\s+#\s?(.*)$', value)
            if cm:
                comment, value = cm.group(1), value[:cm.start()]
            out[m.group(1)] = (value.strip(), comment, ' '.join(block))
        if not line.startswith(' '):
            block = []
    return out


def yaml_default(comment):
    """The value after "Default" (any word) or "default" (a number or a bool)."""
    m = re.search(r'\bDefault:?\s+(\[[^\]]*\]|"[^"]*"|[^\s,;)]+)', comment) or \
        re.search(r'\bdefault:?\s+([-+]?\d[\d.eE+-]*|true|false)\b', comment)
    return normalise(m.group(1).rstrip('.:')) if m else None


# ---------------------------------------------------------------------------------------

class ParameterDocs(unittest.TestCase):
    def setUp(self):
        self.problems = []
        self.notes = []

    def check_node(self, node):
        if 'options_table' in node:
            code = options_table_parameters(node['options_table'])
        else:
            code = code_parameters(node)
        if node.get('filters'):
            filt, _ = filter_parameters()
            code.pop('filter', None)
            code['filter'] = 'decoupled'
        text = read(node['readme'])
        rows = table_after(text, node['readme_heading'], node.get('readme_skip_tables', 0))
        where = '%s (%s)' % (node['name'], node['readme'])
        if rows is None:
            self.problems.append('%s: no parameter table after "%s"' % (where, node['readme_heading']))
            return
        doc = readme_rows(rows)
        if node.get('filters'):
            frows = table_after(text, '### Filter parameters')
            if frows is None:
                self.problems.append('%s: no table after "### Filter parameters"' % where)
            else:
                fdoc = readme_rows(frows)
                self.check_filters(filt, fdoc, frows)
        for name, d in sorted(code.items()):
            if d is UNREADABLE:
                self.problems.append('%s: ~%s: the default cannot be read from the code (%s)' % (
                    where, name, 'build virtual_board_capture and source the devel space'
                    if 'options_table' in node else 'teach parameter_docs_check.py its form'))
                continue
            if name not in doc:
                self.problems.append('%s: ~%s (default %s) has no README row' % (where, name, show(d)))
            elif not same(d, doc[name][0]):
                self.problems.append('%s: ~%s default %s in the code, %s in the README'
                                     % (where, name, show(d), show(doc[name][0])))
            if d is UNKNOWN:
                self.notes.append('%s: ~%s: default not readable from the code' % (node['name'], name))
        for name in sorted(set(doc) - set(code)):
            if '<' in name or '/' in name:
                continue                                   # patterns like calibration/<sensor>/<key>
            if node.get('filters') and name == 'every':
                continue
            self.problems.append('%s: README row ~%s is not a parameter the node reads' % (where, name))
        if 'yaml' in node:
            self.check_yaml(node, code, filt if node.get('filters') else {})

    def check_yaml(self, node, code, filt):
        for key, (value, comment, block) in sorted(yaml_entries(node['yaml']).items()):
            where = '%s key %s' % (node['yaml'], key)
            if key in code:
                d = code[key]
            elif key in filt:
                d = filt[key]
            else:
                self.problems.append('%s: not a parameter of %s' % (where, node['name']))
                continue
            stated = yaml_default(comment) if comment else None
            if stated is None:                             # the comment block right above
                stated = yaml_default(block) if len(re.findall(r'[Dd]efault', block)) == 1 else None
            if stated is not None:
                if not same(stated, d):
                    self.problems.append('%s: comment says default %s, the code %s' % (where, show(stated), show(d)))
            elif not same(normalise(value), d):
                self.problems.append('%s: value %s differs from the default %s and the comment does '
                                     'not say "Default %s"' % (where, value, show(d), show(d)))

    def check_filters(self, defaults, fdoc, frows):
        _, applies = filter_parameters()
        cfg = read('imu_fusion/cfg/Orientation.cfg')
        entries = {}
        for m in re.finditer(r'gen\.add\("(\w+)",\s*(?:double_t|bool_t),\s*\d+,\s*"((?:[^"\\]|\\.)*)",\s*([^,)]+)[,)]', cfg):
            entries[m.group(1)] = (m.group(2), normalise(m.group(3)))
        header = [h.lower() for h in frows[0]]
        fi = header.index('filters') if 'filters' in header else None
        for name, d in sorted(defaults.items()):
            if name not in entries:
                self.problems.append('Orientation.cfg: no entry for filter parameter %s' % name)
            else:
                desc, cd = entries[name]
                if not same(cd, d):
                    self.problems.append('Orientation.cfg: %s default %s, the core %s' % (name, show(cd), show(d)))
                fm = re.search(r'\[([^\]]*)\]\s*$', desc)
                listed = set(x.strip() for x in fm.group(1).split(',')) if fm else set()
                if listed != applies[name]:
                    self.problems.append('Orientation.cfg: %s says [%s], the filters reading it are [%s]'
                                         % (name, ', '.join(sorted(listed)), ', '.join(sorted(applies[name]))))
            if name not in fdoc:
                self.problems.append('imu_fusion/README.md filter table: no row for %s (default %s)' % (name, show(d)))
                continue
            if not same(fdoc[name][0], d):
                self.problems.append('imu_fusion/README.md filter table: %s default %s, the core %s'
                                     % (name, show(fdoc[name][0]), show(d)))
            if fi is not None:
                row = fdoc[name][1]
                cell = row[fi] if fi < len(row) else ''
                listed = set(re.findall(r'\w+', cell))
                if 'all' in listed:
                    listed = set(FILTER_STRUCTS)
                if listed != applies[name]:
                    self.problems.append('imu_fusion/README.md filter table: %s applies to [%s], the code: [%s]'
                                         % (name, ', '.join(sorted(listed)), ', '.join(sorted(applies[name]))))
        for name in sorted(set(entries) - set(defaults)):
            self.problems.append('Orientation.cfg: %s is no filter\'s parameter' % name)
        for name in sorted(set(fdoc) - set(defaults)):
            self.problems.append('imu_fusion/README.md filter table: %s is no filter\'s parameter' % name)

    def test_every_parameter_documented_with_its_default(self):
        for node in NODES:
            self.check_node(node)
        for n in self.notes:
            print('note: ' + n)
        self.assertEqual(self.problems, [], '\n' + '\n'.join(self.problems))


if __name__ == '__main__':
    if any(a.startswith('--gtest_output') for a in sys.argv):   # catkin's run_tests
        import rosunit
        rosunit.unitrun('imu_stack_tests', 'parameter_docs', ParameterDocs)
    else:
        unittest.main()
