"""An evaluator of the IEC 61131-3 Structured Text subset antisway generates, on blark's
syntax tree: no Structured Text compiler is installable here, so the tests run the
generated function blocks through this and compare them with the C and Python.

The subset and its rules (each pinned by ``test_st_eval.py``, which also proves that a
broken rule is caught):

* **Types.** ``LREAL`` (IEEE 754 double, Python's float), ``BOOL``, the signed integers
  ``SINT``, ``INT``, ``DINT``, ``LINT`` and the bit string ``DWORD`` (their ranges checked
  on every store), ``ARRAY[lo..hi, ...] OF`` those, bounds checked on every access, and
  instances of the program's function blocks. Arithmetic mixing an integer and an
  ``LREAL`` is refused: the code converts explicitly. ``AND``/``OR`` of two integers (the
  ``DWORD`` status words) are bitwise.
* **Integer arithmetic.** ``/`` truncates toward zero and ``MOD`` takes the dividend's sign
  (``-7 / 2 = -3``, ``-7 MOD 3 = -1``, IEC 61131-3 Table 29); a zero divisor is an error.
* **LREAL arithmetic.** The IEEE operations; division by zero is an error (the generated
  code must not divide by zero); comparisons with NaN are false, ``<>`` true.
* **Conversions.** ``LINT_TO_LREAL`` (and the other ``*_TO_LREAL``) exact;
  ``DINT_TO_LINT`` exact, ``LINT_TO_DINT`` refused outside ``DINT``'s range;
  ``TRUNC_LINT``/``TRUNC_DINT``/``TRUNC`` toward zero; ``LREAL_TO_DINT``/``LREAL_TO_LINT``
  round to nearest, ties to even (IEC 61131-3 Table 22, note b).
* **Statements.** ``:=``, ``IF``/``ELSIF``/``ELSE``, ``FOR`` (its bounds evaluated once on
  entry, the end inclusive, ``BY`` a non-zero step), ``RETURN``; ``AND``/``OR``/``XOR``
  evaluate both operands. Functions: ``VAR_INPUT`` by value, ``VAR_IN_OUT`` by reference
  (a scalar's value copied back on return), locals fresh each call, the result the
  variable named as the function; a call may stand as a statement. A function block
  instance called as a statement keeps its variables, and its outputs read as
  ``Instance.Output``. ``EXPT``, ``SQRT``, ``COS``, ``SIN``, ``ATAN``, ``ABS``.

Each statement list is translated once into one Python function (the LREAL and integer
operations and the in-bounds array accesses on a fast path, everything else through the
rules), so a controller's sample takes milliseconds rather than tens of them.
"""
from __future__ import annotations

import dataclasses
import fcntl
import functools
import hashlib
import math
import os
import pathlib
import pickle
import re

import blark
from blark import parse_source_code
from blark import transform as tf

INT_RANGES = {"SINT": 8, "INT": 16, "DINT": 32, "LINT": 64}
#: The unsigned bit strings: their widths.
BIT_RANGES = {"DWORD": 32}

#: Each integer type's values, [lo, hi).
_BOUNDS = {**{k: (0, 2 ** b) for k, b in BIT_RANGES.items()},
           **{k: (-2 ** (b - 1), 2 ** (b - 1)) for k, b in INT_RANGES.items()}}

#: The most passes of one FOR the evaluator takes (the generated code's loops are shorter).
MAX_PASSES = 100_000


class StError(Exception):
    """The code did something the subset leaves undefined (a bound, a range, a type)."""


#: Where parsed trees are kept by their text's digest, shared by the test run's workers
#: (unset: in this process only). blark's Earley parse of a file of tables takes seconds.
PARSE_CACHE_ENV = "ANTISWAY_ST_PARSE_CACHE"


#: A flat list of at least this many literals initialising an array is read here, not by
#: blark, whose Earley parse of a long list takes time quadratic in its length (the
#: planned moves' tables are tens of thousands of values).
LIFT_MIN = 64

#: An IEC 61131-3 integer or real literal, as the generated code writes them.
_LITERAL = re.compile(r"[+-]?\d+(\.\d+([Ee][+-]?\d+)?)?")
_DECLARED = re.compile(r"(\w+)\s*:\s*ARRAY\s*\[[^\[\]]*\]\s*OF\s+\w+\s*$", re.IGNORECASE)
_POU = re.compile(r"^\s*(?:FUNCTION_BLOCK|FUNCTION)\s+(\w+)", re.IGNORECASE | re.MULTILINE)


def lift_tables(text: str, lift_min: int = LIFT_MIN):
    """``text`` with each long flat list of literals initialising a one-dimensional array
    cut to ``[0]``, and the lists' values: ``{(POU, variable): [values]}`` (upper case).

    Each element must be a plain decimal literal (:data:`_LITERAL`: the generated code
    writes no other), else :class:`StError` names it: a list cut here is checked at least
    as strictly as blark checks one (which also takes names, expressions and other radixes).
    """
    out, tables, at = [], {}, 0
    for m in re.finditer(r":=\s*\[([^\[\]]*)\]", text):
        items = m.group(1).split(",")
        declared = _DECLARED.search(text, max(0, m.start() - 300), m.start())
        if len(items) < lift_min or declared is None:
            continue
        pous = [p.group(1) for p in _POU.finditer(text, 0, m.start())]
        values = []
        for item in items:
            item = item.strip()
            if not _LITERAL.fullmatch(item):
                raise StError(f"{declared.group(1)}: {item[:40]!r} is not a literal")
            values.append(float(item) if "." in item else int(item))
        tables[(pous[-1].upper() if pous else "", declared.group(1).upper())] = values
        out.append(text[at:m.start()] + ":= [0]")
        at = m.end()
    out.append(text[at:])
    return "".join(out), tables


def _parse(text: str):
    """blark's tree of ``text`` (its long tables lifted, :func:`lift_tables`), and the
    tables."""
    text, tables = lift_tables(text)
    res = parse_source_code(text)
    if res.exception is not None:
        raise StError(f"blark could not parse it: {res.exception}")
    return res.transform(), tables


@functools.lru_cache(maxsize=64)
def parsed(text: str):
    """blark's syntax tree of ``text`` and its lifted tables (:func:`_parse`): parsed once
    per text, and kept on disk by the text's digest (and blark's version) where
    :data:`PARSE_CACHE_ENV` names a directory.
    A worker that finds another parsing the same text waits for its tree."""
    root = os.environ.get(PARSE_CACHE_ENV)
    if not root:
        return _parse(text)
    key = hashlib.sha256(f"{blark.__version__}\0{LIFT_MIN}\0{text}".encode()).hexdigest()
    path = pathlib.Path(root) / f"{key}.pickle"
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            with open(path, "rb") as f:
                return pickle.load(f)
        except (OSError, EOFError, pickle.UnpicklingError):
            pass  # not kept yet (or cut short): parsed and kept below
        tree = _parse(text)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        with open(tmp, "wb") as f:
            pickle.dump(tree, f, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
        return tree


class Rules:
    """The subset's arithmetic; a test replaces one rule to prove the semantics tests
    catch it."""

    @staticmethod
    def int_div(a: int, b: int) -> int:
        if b == 0:
            raise StError("integer division by zero")
        q = abs(a) // abs(b)
        return q if (a >= 0) == (b >= 0) else -q

    @staticmethod
    def int_mod(a: int, b: int) -> int:
        if b == 0:
            raise StError("MOD by zero")
        return a - Rules.int_div(a, b) * b

    @staticmethod
    def real_div(a: float, b: float) -> float:
        if b == 0.0:
            raise StError("LREAL division by zero")
        return a / b

    @staticmethod
    def trunc(x: float) -> int:
        if not math.isfinite(x):
            raise StError(f"TRUNC of {x!r}")
        return math.trunc(x)

    @staticmethod
    def to_int(x: float) -> int:
        if not math.isfinite(x):
            raise StError(f"conversion of {x!r} to an integer")
        return round(x)  # ties to even

    #: Whether a FOR's end bound is read once, on entry.
    for_bound_once = True
    #: Whether array indices are checked against the declared bounds.
    check_bounds = True
    #: Whether a scalar VAR_IN_OUT's value goes back to the caller's variable.
    copy_back_inouts = True
    #: Whether an array of arrays is indexed one bracket per level (``T[i][j]``).
    check_levels = True


class _Return(Exception):
    """A ``RETURN`` statement: unwinds to the POU's activation."""


@dataclasses.dataclass
class _Array:
    name: str
    dims: list          # [(lo, hi), ...]
    elem: str
    data: list
    levels: tuple = ()  # an array of arrays: the subscripts of each level, outermost first

    def __post_init__(self):
        self.key = self.levels or (len(self.dims),)

    def check(self, subs, values, rules):
        """``values``, once the subscripts' shape ``subs[0]`` is found to fit the levels."""
        if subs[0] != self.key and (rules.check_levels or len(values) != len(self.dims)):
            raise StError(f"{self.name}: subscripts {subs[0]} for its levels "
                          f"{self.levels or (len(self.dims),)}")
        return values

    def _flat(self, idx, rules):
        if len(idx) == 1 == len(self.dims):  # the common cases, in bounds
            (i,), ((lo, hi),) = idx, self.dims
            if type(i) is int and lo <= i <= hi:
                return i - lo
        elif len(idx) == 2 == len(self.dims):
            (i, j), ((lo, hi), (lo2, hi2)) = idx, self.dims
            if type(i) is int and type(j) is int and lo <= i <= hi and lo2 <= j <= hi2:
                return (i - lo) * (hi2 - lo2 + 1) + (j - lo2)
        if len(idx) != len(self.dims):
            raise StError(f"{self.name}: {len(idx)} subscripts for {len(self.dims)} dimensions")
        flat = 0
        for i, (lo, hi) in zip(idx, self.dims):
            if not isinstance(i, int) or isinstance(i, bool):
                raise StError(f"{self.name}: a subscript must be an integer (got {i!r})")
            if rules.check_bounds and not lo <= i <= hi:
                raise StError(f"{self.name}[{', '.join(map(str, idx))}] outside [{lo}..{hi}]")
            flat = flat * (hi - lo + 1) + (i - lo)
        return flat % len(self.data)


def _name(tok) -> str:
    return str(tok).upper()


def _zero(elem: str):
    return 0.0 if elem == "LREAL" else (False if elem == "BOOL" else 0)


class Program:
    """Parsed Structured Text: its functions and function blocks.

    Parameters
    ----------
    *texts : str
        Source files (each parsed by blark).
    rules : Rules, optional
    """

    def __init__(self, *texts, rules=Rules):
        self.rules = rules
        self.pous = {}
        self.compiled = {}  # id(node) -> (node, its compiled function)
        self.templates = {}  # id(POU) -> its declared variables, initialised
        self.tables = {}  # (POU, variable) -> the values of a lifted table
        for text in texts:
            tree, tables = parsed(text)
            self.tables.update(tables)
            for item in tree.items:
                self.pous[_name(item.name)] = item

    def instance(self, name: str) -> "Instance":
        """A new instance of the function block ``name``, its variables initialised."""
        return Instance(self, self.pous[name.upper()])

    def call_function(self, name: str, **args):
        """Call the function ``name`` with its inputs by name; its result."""
        fn = self.pous[name.upper()]
        frame = Frame(self, fn)
        for k, v in args.items():
            frame.store(k.upper(), v)
        frame.run(fn.body)
        return frame.vars[_name(fn.name)]


class Frame:
    """The variables of one POU's activation and the statements' evaluation."""

    def __init__(self, program: Program, pou):
        self.p, self.rules = program, program.rules
        made = program.templates.get(id(pou))
        if made is None:  # the declarations, evaluated once per POU
            self._declare_all(pou)
            made = program.templates[id(pou)] = (self.types, dict(self.vars), self.constants,
                                                 self.inouts)
        self.types, values, self.constants, self.inouts = made
        self.vars = {k: self._fresh(k, v) for k, v in values.items()}

    def _fresh(self, name, v):
        """A variable's initial value for a new activation (a constant array shared)."""
        if isinstance(v, _Array) and name not in self.constants:
            return _Array(v.name, v.dims, v.elem, list(v.data), v.levels)
        if isinstance(v, _BlockType):
            return Instance(self.p, self.p.pous[v.name])
        return v

    def _declare_all(self, pou):
        self.vars, self.types = {}, {}
        self.pou_name = _name(pou.name)
        self.constants, self.inouts = set(), set()
        if isinstance(pou, tf.Function):
            ret = _name(pou.return_type.type_name if hasattr(pou.return_type, "type_name")
                        else pou.return_type.type)
            self.types[_name(pou.name)] = ret
            self.vars[_name(pou.name)] = _zero(ret)
        for block in pou.declarations:
            constant = block.attrs is not None and "CONSTANT" in str(block.attrs).upper()
            inout = isinstance(block, tf.InputOutputDeclarations)
            for item in block.items:
                for dv in item.variables:
                    name = _name(dv.variable.name)
                    self._declare(name, item.init)
                    if constant:
                        self.constants.add(name)
                    if inout:
                        self.inouts.add(name)

    def _declare(self, name, init):
        if isinstance(init, tf.ArrayTypeInitialization):
            spec, dims, levels = init.spec, [], []
            while isinstance(spec, tf.ArraySpecification):  # ARRAY[..] OF ARRAY[..] OF ..
                dims += [(self.eval(r.start), self.eval(r.stop)) for r in spec.subranges]
                levels.append(len(spec.subranges))
                spec = spec.type
            elem = _name(spec.type_name)
            size = math.prod(hi - lo + 1 for lo, hi in dims)
            data = [_zero(elem)] * size
            if init.value is not None and len(levels) > 1:  # each level's brackets, complete
                sizes, at = [], 0
                for n in levels:
                    sizes.append(math.prod(hi - lo + 1 for lo, hi in dims[at:at + n]))
                    at += n
                data = [self._coerce(elem, v, name) for v in self._nested(init.value, sizes, name)]
            elif init.value is not None:
                lifted = self.p.tables.get((self.pou_name, name))
                values = list(self._flatten(init.value)) if lifted is None else lifted
                if len(values) > size:
                    raise StError(f"{name}: {len(values)} initial values for {size} elements")
                data[:len(values)] = [self._coerce(elem, v, name) for v in values]
            self.vars[name] = _Array(name, dims, elem, data, tuple(levels) if len(levels) > 1 else ())
            self.types[name] = "ARRAY"
        elif _name(init.spec.type) in self.p.pous:  # a function block instance
            fb = _name(init.spec.type)
            if not isinstance(self.p.pous[fb], tf.FunctionBlock) or init.value is not None:
                raise StError(f"{name}: {fb} is not a function block to instantiate")
            self.types[name] = fb
            self.vars[name] = _BlockType(fb)
        else:
            elem = _name(init.spec.type)
            self.types[name] = elem
            self.vars[name] = _zero(elem) if init.value is None else self._coerce(
                elem, self.eval(init.value), name)

    @staticmethod
    def _items(node):
        """One bracket's elements (blark's tree holds a list's tail as an unbracketed
        initialisation inside it)."""
        for el in node.elements:
            if (isinstance(el.element, tf.ArrayInitialization) and not el.element.brackets
                    and el.count is None):
                yield from Frame._items(el.element)
            else:
                yield el

    def _nested(self, node, sizes, name):
        items = list(self._items(node))
        if len(items) != sizes[0]:
            raise StError(f"{name}: {len(items)} initial values where its level has {sizes[0]}")
        for el in items:
            if el.count is not None:
                raise StError(f"{name}: a repeat count inside an array of arrays")
            if len(sizes) > 1:
                if not isinstance(el.element, tf.ArrayInitialization):
                    raise StError(f"{name}: a value where an inner array's brackets belong")
                yield from self._nested(el.element, sizes[1:], name)
            elif isinstance(el.element, tf.ArrayInitialization):
                raise StError(f"{name}: brackets where a value belongs")
            else:
                yield self.eval(el.element)

    def _flatten(self, node):
        for el in node.elements:
            n = 1 if el.count is None else self.eval(el.count)
            for _ in range(n):
                if isinstance(el.element, tf.ArrayInitialization):
                    yield from self._flatten(el.element)
                else:
                    yield self.eval(el.element)

    def _coerce(self, elem, v, name):
        if elem == "LREAL":
            if not isinstance(v, float):
                raise StError(f"{name}: an LREAL takes an LREAL (got {v!r})")
            return v
        if elem == "BOOL":
            if not isinstance(v, bool):
                raise StError(f"{name}: a BOOL takes a BOOL (got {v!r})")
            return v
        if isinstance(v, bool) or not isinstance(v, int):
            raise StError(f"{name}: an {elem} takes an integer (got {v!r})")
        if elem not in _BOUNDS:
            raise StError(f"{name}: a {elem} takes no value")
        lo, hi = _BOUNDS[elem]
        if not lo <= v < hi:
            raise StError(f"{name}: {v} outside {elem}'s range")
        return v

    def store(self, name, value, subscripts=None):
        if (subscripts is None and type(value) is float and self.types.get(name) == "LREAL"
                and name not in self.constants):  # the common case, checked in full below
            self.vars[name] = value
            return
        if name in self.constants:
            raise StError(f"{name} is a constant")
        if subscripts is None:
            self.vars[name] = self._coerce(self.types[name], value, name)
            return
        arr = self.vars[name]
        arr.data[arr._flat(subscripts, self.rules)] = self._coerce(arr.elem, value, name)

    # --- statements ---------------------------------------------------------------
    def run(self, body):
        try:
            self.exec_list(body.statements)
        except _Return:
            return  # RETURN ends the activation early; the result is already stored

    def exec_list(self, statements):
        self._body(statements)(self)

    def _body(self, statements):
        """A function ``f(frame)`` running a statement list: the statements written out as
        one Python function (:meth:`_statements`), compiled once."""
        key = ("body", id(statements))
        made = self.p.compiled.get(key)
        if made is None:
            ns = {**_HELPERS, "_n": 0}
            lines = ["def body(f):"] + self._statements(statements, ns, 1)
            exec("\n".join(lines), ns)  # noqa: S102 - our own text
            made = self.p.compiled[key] = (statements, ns["body"])
        return made[1]

    def _statements(self, statements, ns, depth):
        """The lines of Python for ``statements`` at indentation ``depth``: operands taken
        in the language's order, every check of the rules kept."""
        pad = "    " * depth
        lines = []
        for s in statements or ():
            lines += [pad + line for line in self._statement(s, ns, depth)]
        return lines or [pad + "pass"]

    def _statement(self, s, ns, depth):
        def held(value):
            ns["_n"] += 1
            ns[f"_h{ns['_n']}"] = value
            return f"_h{ns['_n']}"

        def block(sl):
            return [line[4 * depth:] for line in self._statements(
                sl.statements if sl is not None else (), ns, depth + 1)]
        if isinstance(s, tf.AssignmentStatement):
            v = "_v"  # one value at a time: the stores take it before the next
            lines = [f"{v} = {self._source(s.expression, ns)}"]
            for target in s.variables:
                if isinstance(target, tf.SimpleVariable):
                    name = _name(target.name)
                    if self.types.get(name) == "LREAL" and name not in self.constants:
                        lines.append(f"if type({v}) is float: f.vars[{name!r}] = {v}")
                        lines.append(f"else: f.store({name!r}, {v})")
                    else:
                        lines.append(f"f.store({name!r}, {v})")
                elif isinstance(target, tf.MultiElementVariable):
                    name, elements = _name(target.name.name), list(target.elements)
                    subs = held(self._subscripts(elements))
                    srcs = [self._source(x, ns) for el in elements for x in el.subscripts]
                    if len(srcs) == 1:
                        lines.append(f"_store1(f, {name!r}, {v}, {srcs[0]}, {subs})")
                    else:
                        lines.append(f"_store(f, {name!r}, {v}, [{', '.join(srcs)}], {subs})")
                else:
                    raise StError(f"assignment target outside the subset: {type(target).__name__}")
            return lines
        if isinstance(s, tf.IfStatement):
            lines = [f"if f._bool({self._source(s.if_expression, ns)}):"] + block(s.statements)
            for c in s.else_ifs:
                lines += [f"elif f._bool({self._source(c.if_expression, ns)}):"] + block(c.statements)
            if s.else_clause is not None:
                lines += ["else:"] + block(s.else_clause.statements)
            return lines
        if isinstance(s, tf.ForStatement):
            start = self._source(s.from_, ns)
            step = "1" if s.step is None else self._source(s.step, ns)
            return ([f"for _ in _passes(f, {_name(s.control.name)!r}, {start}, {step}, "
                     f"{held(self._ex(s.to))}):"] + block(s.statements))
        if isinstance(s, tf.ReturnStatement):
            return ["raise _Return()"]
        if isinstance(s, tf.FunctionCallStatement):
            return [f"f._call_statement({held(s)})"]
        raise StError(f"statement outside the subset: {type(s).__name__}")

    def _call_statement(self, s):
        target = self.vars.get(_name(s.name.name))
        if isinstance(target, Instance):  # a function block's call: its inputs, one run
            for prm in s.parameters:
                if not isinstance(prm, tf.InputParameterAssignment) or prm.name is None:
                    raise StError(f"{_name(s.name.name)}: call its inputs by name")
                pname = _name(prm.name.name)
                if pname not in target.inputs:
                    raise StError(f"{_name(s.name.name)}: {pname} is not an input")
                target.frame.store(pname, self.eval(prm.value))
            target.frame.run(target.fb.body)
        else:
            self._call(s)  # a function's call, its result dropped

    @staticmethod
    def _bool(v):
        if not isinstance(v, bool):
            raise StError(f"a condition must be a BOOL (got {v!r})")
        return v

    # --- expressions --------------------------------------------------------------
    def eval(self, e):
        """The value of expression ``e`` (compiled once, then called)."""
        return self._ex(e)(self)

    def _ex(self, e):
        fn = self.p.compiled.get(id(e))
        if fn is None:
            fn = self.p.compiled[id(e)] = (e, self._compile(e))
        return fn[1]

    def _subscripts(self, elements):
        """The shape of ``T[i, j]`` / ``T[i][j]`` and its subscripts' compiled functions."""
        return (tuple(len(el.subscripts) for el in elements),
                [self._ex(x) for el in elements for x in el.subscripts])

    def _compile(self, e):
        """A function ``f(frame) -> value`` for ``e``: its operators and array reads
        written out as one Python expression (:meth:`_source`), compiled once."""
        ns = {**_HELPERS, "_n": 0}
        return eval(f"lambda f: {self._source(e, ns)}", ns)  # noqa: S307 - our own text

    def _source(self, e, ns, depth=0):
        """Python source for ``e``: names read from ``f.vars``; the LREAL operations and
        the in-bounds array reads on a fast path, anything else by :meth:`_binary` and
        :meth:`_eval_node` with the same checks; operands in the same order."""
        def held(value):  # a literal, a node or a subscripts' shape, by name
            name = f"_k{len(ns)}"
            ns[name] = value
            return name
        if isinstance(e, (tf.Integer, tf.HexInteger, tf.Real, tf.Boolean)):
            return held(self._eval_node(e))
        if isinstance(e, tf.SimpleVariable):
            return f"f.vars[{_name(e.name)!r}]"
        if isinstance(e, tf.MultiElementVariable) and isinstance(e.elements[0], tf.FieldSelector):
            (field,) = e.elements
            name, member = _name(e.name.name), _name(field.field.name)
            return f"_output(f, {name!r}, {member!r})"
        if isinstance(e, tf.MultiElementVariable):
            name, elements = _name(e.name.name), list(e.elements)
            subs = self._subscripts(elements)
            srcs = [self._source(x, ns, depth + 1) for el in elements for x in el.subscripts]
            if len(srcs) in (1, 2):
                return f"_element{len(srcs)}(f, {name!r}, {', '.join(srcs)}, {held(subs)})"
            return f"_element(f, {name!r}, [{', '.join(srcs)}], {held(subs)})"
        if isinstance(e, tf.ParenthesizedExpression):
            return self._source(e.expr, ns, depth)
        if isinstance(e, tf.BinaryOperation):
            op = str(e.op).upper()
            left, right = self._source(e.left, ns, depth + 1), self._source(e.right, ns, depth + 1)
            if op in _PYTHON_OPS:  # two LREALs or two integers: the operation; else the rules
                # the operands' names by nesting depth, so a body has few locals (a frame of
                # thousands is allocated and freed on every call)
                a, b = f"_a{depth}", f"_b{depth}"
                return (f"({a} {_PYTHON_OPS[op]} {b} if type({a} := {left}) is type({b} := {right})"
                        f" in _NUMBERS else f._binary({op!r}, {a}, {b}))")
            return f"f._binary({op!r}, {left}, {right})"
        if isinstance(e, tf.UnaryOperation) and str(e.op).upper() in ("NOT", "-"):
            inner = self._source(e.expr, ns, depth)
            return f"(not f._bool({inner}))" if str(e.op).upper() == "NOT" else f"_negate({inner})"
        return f"f._eval_node({held(e)})"

    def _eval_node(self, e):
        """A literal's value, or a call's (the nodes :meth:`_compile` does not take apart)."""
        if isinstance(e, tf.HexInteger):
            return int(str(e.value).replace("_", ""), 16)
        if isinstance(e, tf.Integer):
            return int(str(e.value).replace("_", ""))
        if isinstance(e, tf.Real):
            return float(str(e.value).replace("_", ""))
        if isinstance(e, tf.Boolean):
            return str(e.value).upper() == "TRUE"
        if isinstance(e, tf.UnaryOperation):  # NOT and - are compiled
            raise StError(f"unary {str(e.op).upper()}")
        if isinstance(e, tf.FunctionCall):
            return self._call(e)
        raise StError(f"expression outside the subset: {type(e).__name__}")

    def _binary(self, op, a, b):
        if op in ("AND", "OR", "XOR") and not isinstance(a, bool) and isinstance(a, int):
            if isinstance(b, bool) or not isinstance(b, int) or a < 0 or b < 0:
                raise StError(f"bitwise {op} takes two bit strings ({a!r}, {b!r})")
            return {"AND": a & b, "OR": a | b, "XOR": a ^ b}[op]
        if op in ("AND", "OR", "XOR"):
            a, b = self._bool(a), self._bool(b)
            return {"AND": a and b, "OR": a or b, "XOR": a != b}[op]
        kinds = {type(a), type(b)}
        if bool in kinds:
            if op in ("=", "<>") and kinds == {bool}:
                return (a == b) if op == "=" else (a != b)
            raise StError(f"{op} on a BOOL")
        if len(kinds) != 1:
            raise StError(f"{op} mixes an integer and an LREAL ({a!r}, {b!r}): convert explicitly")
        real = isinstance(a, float)
        if op == "+":
            return a + b
        if op == "-":
            return a - b
        if op == "*":
            return a * b
        if op == "/":
            return self.rules.real_div(a, b) if real else self.rules.int_div(a, b)
        if op == "MOD":
            if real:
                raise StError("MOD of an LREAL")
            return self.rules.int_mod(a, b)
        if op == "<":
            return a < b
        if op == "<=":
            return a <= b
        if op == ">":
            return a > b
        if op == ">=":
            return a >= b
        if op == "=":
            return a == b
        if op == "<>":
            return a != b
        raise StError(f"operator outside the subset: {op}")

    def _call(self, e):
        name = _name(e.name.name)
        params = e.parameters
        if name in self.p.pous:
            fn = self.p.pous[name]
            if not isinstance(fn, tf.Function):
                raise StError(f"{name} is not a function")
            frame = Frame(self.p, fn)
            back = []
            for prm in params:
                if not isinstance(prm, tf.InputParameterAssignment) or prm.name is None:
                    raise StError(f"{name}: call its inputs by name")
                pname = _name(prm.name.name)
                if pname in frame.inouts:  # VAR_IN_OUT: by reference, to a variable
                    if not isinstance(prm.value, tf.SimpleVariable):
                        raise StError(f"{name}: {pname} takes a variable")
                    mine, theirs = frame.vars[pname], _name(prm.value.name)
                    if isinstance(mine, _Array):
                        arr = self.vars[theirs]
                        if (not isinstance(arr, _Array) or arr.dims != mine.dims or arr.elem != mine.elem
                                or arr.levels != mine.levels):
                            raise StError(f"{name}: {pname} is not an array of the declared shape")
                        frame.vars[pname] = arr
                    else:
                        if self.types.get(theirs) != frame.types[pname]:
                            raise StError(f"{name}: {pname} takes a {frame.types[pname]}")
                        frame.store(pname, self.vars[theirs])
                        back.append((theirs, pname))
                else:
                    frame.store(pname, self.eval(prm.value))
            frame.run(fn.body)
            for theirs, pname in back if self.rules.copy_back_inouts else ():
                self.store(theirs, frame.vars[pname])
            return frame.vars[name]
        args = [self.eval(prm.value) for prm in params]
        if name in ("TRUNC", "TRUNC_LINT", "TRUNC_DINT", "LREAL_TRUNC_LINT"):
            (x,) = args
            self._real(x, name)
            return self.rules.trunc(x)
        if name in ("LREAL_TO_DINT", "LREAL_TO_LINT", "LREAL_TO_INT"):
            (x,) = args
            self._real(x, name)
            return self.rules.to_int(x)
        if name in ("DINT_TO_LINT", "LINT_TO_DINT"):
            (x,) = args
            if isinstance(x, bool) or not isinstance(x, int):
                raise StError(f"{name} takes an integer (got {x!r})")
            return self._coerce(name[-4:], x, name)
        if name in ("LINT_TO_LREAL", "DINT_TO_LREAL", "INT_TO_LREAL"):
            (x,) = args
            if isinstance(x, bool) or not isinstance(x, int):
                raise StError(f"{name} takes an integer (got {x!r})")
            return float(x)
        if name == "EXPT":
            a, b = args
            self._real(a, name)
            self._real(b, name)
            return math.pow(a, b)
        if name == "SQRT":
            (x,) = args
            self._real(x, name)
            if x < 0.0:
                raise StError("SQRT of a negative")
            return math.sqrt(x)
        if name in ("COS", "SIN", "ATAN"):
            (x,) = args
            self._real(x, name)
            return {"COS": math.cos, "SIN": math.sin, "ATAN": math.atan}[name](x)
        if name == "ABS":
            (x,) = args
            return abs(x)
        raise StError(f"function outside the subset: {name}")

    @staticmethod
    def _real(x, name):
        if not isinstance(x, float):
            raise StError(f"{name} takes an LREAL (got {x!r})")


def _output(f, name, member):
    inst = f.vars[name]
    if not isinstance(inst, Instance) or member not in inst.outputs:
        raise StError(f"{name}.{member} is not a function block's output")
    return inst.frame.vars[member]


def _element(f, name, values, subs):
    arr = f.vars[name]
    return arr.data[arr._flat(arr.check(subs, values, f.rules), f.rules)]


def _element1(f, name, i, subs):
    arr = f.vars[name]
    if type(i) is int and arr.key == subs[0]:  # the common case, in bounds
        (lo, hi), = arr.dims
        if lo <= i <= hi:
            return arr.data[i - lo]
    return _element(f, name, [i], subs)


def _element2(f, name, i, j, subs):
    arr = f.vars[name]
    if type(i) is int and type(j) is int and arr.key == subs[0] and len(arr.dims) == 2:
        (lo, hi), (lo2, hi2) = arr.dims
        if lo <= i <= hi and lo2 <= j <= hi2:
            return arr.data[(i - lo) * (hi2 - lo2 + 1) + (j - lo2)]
    return _element(f, name, [i, j], subs)


def _passes(f, name, start, step, end_of):
    """A FOR's passes: its counter stored before each (its bounds checked, the end read
    once on entry unless the rules say otherwise)."""
    if not all(isinstance(v, int) and not isinstance(v, bool) for v in (start, step)):
        raise StError("FOR bounds must be integers")
    if step == 0:
        raise StError("FOR with a zero step")
    end = end_of(f)
    i = start
    # every value the counter takes fits its type: stored without the check
    lo, hi = _BOUNDS.get(f.types.get(name), (0, 0))
    if (f.rules.for_bound_once and name not in f.constants and type(end) is int
            and lo <= min(start, end) and max(start, end) < hi):
        passes = range(start, end + (1 if step > 0 else -1), step)
        for i in passes[:MAX_PASSES]:
            f.vars[name] = i
            yield
        if len(passes) >= MAX_PASSES:
            raise StError(f"FOR {name} ran past {MAX_PASSES} passes")
        return
    for n in range(MAX_PASSES + 1):
        if n == MAX_PASSES:
            raise StError(f"FOR {name} ran past {MAX_PASSES} passes")
        if not f.rules.for_bound_once:
            end = end_of(f)
        if (step > 0 and i > end) or (step < 0 and i < end):
            return
        f.store(name, i)
        yield
        i += step


def _store(f, name, v, values, subs):
    f.store(name, v, f.vars[name].check(subs, values, f.rules))


def _store1(f, name, v, i, subs):
    arr = f.vars[name]
    if (type(i) is int and type(v) is float and arr.key == subs[0] and arr.elem == "LREAL"
            and name not in f.constants):  # the common case, in bounds
        (lo, hi), = arr.dims
        if lo <= i <= hi:
            arr.data[i - lo] = v
            return
    _store(f, name, v, [i], subs)


def _negate(v):
    if isinstance(v, bool):
        raise StError("negation of a BOOL")
    return -v


#: Python's spelling of the operations whose two LREALs (or two integers: a store checks
#: the range) need no rule.
_PYTHON_OPS = {"+": "+", "-": "-", "*": "*", "<": "<", "<=": "<=", ">": ">", ">=": ">=",
               "=": "==", "<>": "!="}
#: What the generated expressions call (:meth:`Frame._source`).
_HELPERS = {"_output": _output, "_element": _element, "_element1": _element1,
            "_element2": _element2, "_negate": _negate, "_NUMBERS": (float, int),
            "_passes": _passes, "_store": _store, "_store1": _store1, "_Return": _Return}


@dataclasses.dataclass(frozen=True)
class _BlockType:
    """A declared function block instance, made anew for each instance holding it."""
    name: str


class Instance:
    """One function block instance: its variables persist between calls."""

    def __init__(self, program: Program, fb):
        self.fb = fb
        self.frame = Frame(program, fb)
        sections = lambda kind: {_name(dv.variable.name) for b in fb.declarations  # noqa: E731
                                 if isinstance(b, kind) for it in b.items for dv in it.variables}
        self.inputs = sections(tf.InputDeclarations)
        self.outputs = sections(tf.OutputDeclarations)

    def __call__(self, **inputs):
        """Set the inputs by name and run the block once."""
        for k, v in inputs.items():
            self.frame.store(k.upper(), v)
        self.frame.run(self.fb.body)
        return self

    def __getitem__(self, name):
        return self.frame.vars[name.upper()]
