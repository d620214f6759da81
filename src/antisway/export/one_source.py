"""The restricted Python the drive's arithmetic is written in once, printed as C and as
Structured Text.

A *kernel* is a plain Python function whose body keeps to a subset that means the same
in Python, C99 and IEC 61131-3 Structured Text, so that all three run one text:

* **Types**, from the annotations: ``float`` (C ``double``, ST ``LREAL``), ``int``
  (``int``, ``DINT``), ``bool`` and the arrays ``list[float]`` and ``list[int]`` (C
  pointers, ST ``VAR_IN_OUT`` arrays of a size given when the ST is printed), and
  ``list[int16]``, a table of 16-bit integers that is only read (C ``const short *``, ST
  ``INT``; its elements are ``int``; the kernel's module binds ``int16 = int``, and Python
  passes it a list of ints or an int64 array, since a narrower one would wrap). The result
  is ``float``, ``int``, ``bool`` or ``None``. A local takes the type of its first
  assignment and keeps it.
* **No implicit conversion**: both operands of an operator have one type (``float(i)``
  converts an ``int``, ``int(x)`` a float, toward zero, as C's cast and ST's ``TRUNC``
  do: the kernel keeps ``x`` within ``int``'s 32 bits), ``/`` is between floats only, and
  ``sqrt``, ``cos``, ``sin``, ``atan`` (of a float, ``from math import ...``; C's
  ``<math.h>`` functions, ST's ``SQRT``, ``COS``, ``SIN``, ``ATAN``) and ``abs`` are the
  only functions.
* **Statements**: ``=`` to a local or an array element, ``+=``, ``-=``, ``*=``, ``if`` /
  ``elif`` / ``else``, ``for i in range(...)`` with a constant positive step (its bounds
  read once, as ST's ``FOR`` reads them), ``return``. A scalar parameter is not
  assigned (ST's inputs are not variables of the function).
* **Calls to other kernels** (of the caller's module or imported into it), as a statement (a kernel without a
  result) or as ``name = kernel(...)`` (one whose only ``return`` ends it), with arrays
  passed by name: the callee is itself read, then written out in the caller (its locals
  renamed, each scalar argument that is not a name or a constant bound to a local first),
  so the C and the ST are one function each, and Python runs the calls as they read.
* **Expressions** are printed fully parenthesised, in Python's order of evaluation, so
  that C under ``-ffp-contract=off`` and ST round exactly as Python does.

:func:`read` checks a function and gives its :class:`Kernel`; :func:`to_c` and
:func:`to_st` print it. Anything outside the subset is refused with the line it is on
(:class:`SubsetError`).
"""
from __future__ import annotations

import ast
import copy
import inspect
import re
import textwrap
from dataclasses import dataclass

from .st_model import StPou, StVar, st_real

__all__ = ["Kernel", "SubsetError", "read", "to_c", "to_st"]

SCALARS = ("float", "int", "bool")
ARRAYS = {"list[float]": "float", "list[int]": "int", "list[int16]": "int"}
#: Each array's element in C and in ST.
_C_ELEMENTS = {"list[float]": "double", "list[int]": "int", "list[int16]": "short"}
_ST_ELEMENTS = {"list[float]": "LREAL", "list[int]": "DINT", "list[int16]": "INT"}
_C_TYPES = {"float": "double", "int": "int", "bool": "int"}
_ST_TYPES = {"float": "LREAL", "int": "DINT", "bool": "BOOL"}
_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/"}
_AUG = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*"}
_COMPARE_C = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==", ast.NotEq: "!="}
#: Names a kernel may not use: Structured Text's and C's reserved words (ST's in any case).
RESERVED = frozenset("""AND OR XOR NOT MOD IF THEN ELSE ELSIF END_IF FOR TO BY DO END_FOR WHILE
    END_WHILE REPEAT UNTIL END_REPEAT CASE OF END_CASE RETURN EXIT CONTINUE VAR END_VAR
    VAR_INPUT VAR_OUTPUT VAR_IN_OUT VAR_TEMP CONSTANT RETAIN FUNCTION END_FUNCTION
    FUNCTION_BLOCK PROGRAM TRUE FALSE STEP INITIAL_STEP TRANSITION ACTION FROM AT ON TASK WITH
    ARRAY STRUCT TYPE REAL LREAL INT DINT LINT SINT BOOL BYTE WORD DWORD TIME DATE STRING EN
    ENO R_EDGE F_EDGE SQRT ABS MIN MAX SEL LIMIT INT DOUBLE CHAR LONG SHORT UNSIGNED SIGNED
    STATIC CONST VOID STRUCT UNION ENUM SWITCH DEFAULT GOTO BREAK SIZEOF EXTERN REGISTER
    VOLATILE AUTO INLINE RESTRICT MAIN""".split())
_COMPARE_ST = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "=", ast.NotEq: "<>"}


class SubsetError(ValueError):
    """A kernel steps outside the subset (the message names the function and line)."""


@dataclass(frozen=True)
class Kernel:
    """One checked kernel.

    Parameters
    ----------
    name : str
    params : tuple of (str, str)
        Each parameter's name and type (``float``, ``int``, ``bool``, ``list[float]``,
        ``list[int]``), in order.
    returns : str or None
        The result's type.
    local_types : tuple of (str, str)
        Each local's name and type, in order of first assignment.
    written : frozenset of str
        The array parameters the kernel writes.
    body : tuple of ast.stmt
        The statements (the docstring left out).
    doc : str
        The first paragraph of its docstring, on one line.
    """

    name: str
    params: tuple
    returns: str | None
    local_types: tuple
    written: frozenset
    body: tuple
    doc: str

    @property
    def types(self) -> dict:
        return {**dict(self.params), **dict(self.local_types)}


def read(fn) -> Kernel:
    """Check that ``fn`` keeps to the subset and give its kernel.

    Parameters
    ----------
    fn : function
        A module-level function with every parameter and its result annotated.

    Returns
    -------
    Kernel

    Raises
    ------
    SubsetError
        The first construct outside the subset, with its line.
    """
    source = textwrap.dedent(inspect.getsource(fn))
    first = inspect.getsourcelines(fn)[1]
    tree = ast.parse(source).body[0]
    if not isinstance(tree, ast.FunctionDef) or tree.decorator_list:
        raise SubsetError(f"{fn.__name__}: a kernel is a plain function without decorators")
    tree.body = _Inliner(fn).block(tree.body)
    return _Checker(tree, first - 1).kernel()


#: Calls that are the subset's own functions, not kernels.
_BUILTINS = ("sqrt", "cos", "sin", "atan", "abs", "float", "int", "range")
#: The float functions of the subset, each C's and ST's name.
_REAL_FUNCTIONS = {"sqrt": ("sqrt", "SQRT"), "cos": ("cos", "COS"), "sin": ("sin", "SIN"),
                   "atan": ("atan", "ATAN")}


class _Inliner:
    """Calls to other kernels written out in the caller (see the module docstring)."""

    def __init__(self, fn):
        self.fn, self.sites = fn, 0

    def fail(self, node, what):
        raise SubsetError(f"{self.fn.__name__}, a call on its line {node.lineno}: {what}")

    def callee(self, node):
        """The kernel a statement calls (and the name it assigns), else (None, None)."""
        value, target = None, None
        if isinstance(node, ast.Expr):
            value = node.value
        elif isinstance(node, ast.Assign) and len(node.targets) == 1 \
                and isinstance(node.targets[0], ast.Name):
            value, target = node.value, node.targets[0].id
        if not (isinstance(value, ast.Call) and isinstance(value.func, ast.Name)
                and value.func.id not in _BUILTINS):
            return None, None
        fn = self.fn.__globals__.get(value.func.id)
        if not inspect.isfunction(fn):
            self.fail(node, f"{value.func.id} is not a kernel this module defines or imports")
        return value, target

    def block(self, stmts) -> list:
        out = []
        for s in stmts:
            call, target = self.callee(s)
            if call is not None:
                out += self.expand(s, call, target)
                continue
            if isinstance(s, (ast.If, ast.For)):
                s.body = self.block(s.body)
                s.orelse = self.block(s.orelse)
            out.append(s)
        return out

    def expand(self, node, call, target) -> list:
        kernel = read(self.fn.__globals__[call.func.id])
        if call.keywords or len(call.args) != len(kernel.params):
            self.fail(node, f"{kernel.name} takes {len(kernel.params)} positional arguments")
        body = [copy.deepcopy(b) for b in kernel.body]
        returns = [r for b in body for r in ast.walk(b) if isinstance(r, ast.Return)]
        result = None
        if target is not None:
            if kernel.returns is None or not (returns and body[-1] is returns[0]
                                              and len(returns) == 1):
                self.fail(node, f"{kernel.name} is assigned, so it returns once, at its end")
            result = body.pop().value
        elif returns:
            self.fail(node, f"{kernel.name} is called as a statement, so it has no return")
        self.sites += 1
        prefix = f"k{self.sites}_"
        names, bound = {name: prefix + name for name, _ in kernel.local_types}, []
        for (pname, kind), arg in zip(kernel.params, call.args):
            if kind in ARRAYS:
                if not isinstance(arg, ast.Name):
                    self.fail(node, f"array {pname} of {kernel.name} is passed by name")
                names[pname] = arg.id
            elif isinstance(arg, ast.Name):
                names[pname] = arg.id
            elif isinstance(arg, ast.Constant):
                names[pname] = arg
            else:
                names[pname] = prefix + pname
                bound.append(ast.Assign([ast.Name(prefix + pname, ast.Store())], arg,
                                        lineno=node.lineno))
        renamer = _Renamed(names)
        out = bound + [renamer.visit(b) for b in body]
        if result is not None:
            out.append(ast.Assign([ast.Name(target, ast.Store())], renamer.visit(result),
                                  lineno=node.lineno))
        for s in out:
            ast.fix_missing_locations(s)
            for inner in ast.walk(s):
                if hasattr(inner, "lineno"):
                    inner.lineno = node.lineno  # errors point at the call
        return out


class _Renamed(ast.NodeTransformer):
    """Names replaced: by another name, or (a constant argument) by the constant."""

    def __init__(self, names):
        self.names = names

    def visit_Name(self, node):
        new = self.names.get(node.id)
        if new is None:
            return node
        if isinstance(new, ast.Constant):
            return copy.deepcopy(new)
        return ast.Name(new, node.ctx)


class _Checker:
    def __init__(self, fn: ast.FunctionDef, offset: int):
        self.fn, self.offset = fn, offset
        self.param_names = {a.arg for a in fn.args.args}
        self.types: dict = {}
        self.locals: dict = {}
        self.written: set = set()

    def fail(self, node, what: str):
        raise SubsetError(f"{self.fn.name}, line {node.lineno + self.offset}: {what}")

    def kernel(self) -> Kernel:
        fn, args = self.fn, self.fn.args
        if args.vararg or args.kwarg or args.kwonlyargs or args.defaults or args.posonlyargs:
            self.fail(fn, "only plain positional parameters, without defaults")
        params = []
        for a in args.args:
            self.name_ok(a, a.arg)
            kind = ast.unparse(a.annotation) if a.annotation is not None else None
            if kind not in SCALARS and kind not in ARRAYS:
                self.fail(a, f"parameter {a.arg} needs a type among {', '.join((*SCALARS, *ARRAYS))}")
            params.append((a.arg, kind))
            self.types[a.arg] = kind
        returns = ast.unparse(fn.returns) if fn.returns is not None else None
        if returns == "None":
            returns = None
        elif returns not in SCALARS:
            self.fail(fn, "the result must be annotated float, int, bool or None")
        self.returns = returns
        body = list(fn.body)
        doc = ""
        if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                and isinstance(body[0].value.value, str):
            doc = " ".join(body.pop(0).value.value.strip().split("\n\n")[0].split())
        self.block(body)
        return Kernel(fn.name, tuple(params), returns, tuple(self.locals.items()),
                      frozenset(self.written), tuple(body), doc)

    def block(self, stmts):
        for s in stmts:
            self.stmt(s)

    def stmt(self, s):
        if isinstance(s, ast.Assign):
            if len(s.targets) != 1:
                self.fail(s, "one target per assignment")
            self.store(s.targets[0], self.expr(s.value))
        elif isinstance(s, ast.AugAssign):
            if type(s.op) not in _AUG:
                self.fail(s, "only +=, -= and *=")
            kind = self.expr(s.value)
            if self.expr(s.target) != kind:
                self.fail(s, "both sides of an augmented assignment have one type")
            self.store(s.target, kind)
        elif isinstance(s, ast.If):
            if self.expr(s.test) != "bool":
                self.fail(s, "an if tests a bool")
            self.block(s.body)
            self.block(s.orelse)
        elif isinstance(s, ast.For):
            self.loop(s)
        elif isinstance(s, ast.Return):
            kind = None if s.value is None else self.expr(s.value)
            if kind != self.returns:
                self.fail(s, f"the result is {self.returns} (got {kind})")
        else:
            self.fail(s, f"{type(s).__name__} is outside the subset")

    def loop(self, s):
        call = s.iter
        if (not isinstance(s.target, ast.Name) or s.orelse or not isinstance(call, ast.Call)
                or not isinstance(call.func, ast.Name) or call.func.id != "range"
                or call.keywords or not 1 <= len(call.args) <= 3):
            self.fail(s, "a loop is for NAME in range(...), without else")
        if len(call.args) == 3 and not (isinstance(call.args[2], ast.Constant)
                                         and type(call.args[2].value) is int and call.args[2].value > 0):
            self.fail(s, "a loop's step is a positive integer constant")
        for a in call.args:
            if self.expr(a) != "int":
                self.fail(s, "a loop's bounds are int")
        name = s.target.id
        self.name_ok(s, name)
        if name in self.types and self.types[name] != "int":
            self.fail(s, f"{name} is not an int")
        if name in self.param_names:
            self.fail(s, f"the loop variable {name} is a parameter")
        self.types[name] = "int"
        self.locals.setdefault(name, "int")
        for inner in ast.walk(ast.Module(body=s.body, type_ignores=[])):
            if isinstance(inner, (ast.Assign, ast.AugAssign)):
                targets = inner.targets if isinstance(inner, ast.Assign) else [inner.target]
                if any(isinstance(t, ast.Name) and t.id == name for t in targets):
                    self.fail(inner, f"the loop variable {name} is assigned in its loop")
        self.block(s.body)

    def name_ok(self, node, name):
        """A name means one variable in all three languages: not reserved in C or ST, and
        not another's but for case (ST does not tell them apart)."""
        if name.upper() in RESERVED:
            self.fail(node, f"{name} is a reserved word in C or Structured Text")
        if name.upper() == self.fn.name.upper() or re.fullmatch(r"end_\d+", name):
            self.fail(node, f"{name} is the function's result in ST, or a loop bound in C")
        seen = {n.upper(): n for n in self.types}
        if name.upper() in seen and seen[name.upper()] != name:
            self.fail(node, f"{name} and {seen[name.upper()]} differ only in case (one name in ST)")

    def store(self, target, kind):
        if isinstance(target, ast.Name):
            name = target.id
            self.name_ok(target, name)
            if name in self.param_names:
                self.fail(target, f"parameter {name} is not assigned")
            if name in self.types and self.types[name] != kind:
                self.fail(target, f"{name} is {self.types[name]}, not {kind}")
            if kind not in SCALARS:
                self.fail(target, f"{name}: only scalars are assigned")
            self.types[name] = kind
            self.locals.setdefault(name, kind)
        elif isinstance(target, ast.Subscript):
            if self.types.get(getattr(target.value, "id", None)) == "list[int16]":
                self.fail(target, f"{ast.unparse(target.value)} is a 16-bit table, only read")
            if self.expr(target) != kind:
                self.fail(target, f"an element of {ast.unparse(target.value)} is not {kind}")
            self.written.add(target.value.id)
        else:
            self.fail(target, "a target is a name or an array element")

    def expr(self, e) -> str:
        if isinstance(e, ast.Constant):
            if type(e.value) in (bool, int, float):
                return type(e.value).__name__
            self.fail(e, f"constant {e.value!r} is outside the subset")
        if isinstance(e, ast.Name):
            if e.id not in self.types:
                self.fail(e, f"{e.id} is used before it is assigned")
            kind = self.types[e.id]
            if kind in ARRAYS:
                self.fail(e, f"the array {e.id} is used whole")
            return kind
        if isinstance(e, ast.Subscript):
            if not isinstance(e.value, ast.Name) or self.types.get(e.value.id) not in ARRAYS:
                self.fail(e, "only an array parameter is indexed")
            if self.expr(e.slice) != "int":
                self.fail(e, "an index is one int")
            return ARRAYS[self.types[e.value.id]]
        if isinstance(e, ast.BinOp):
            if type(e.op) not in _BINOPS:
                self.fail(e, f"operator {type(e.op).__name__} is outside the subset")
            a, b = self.expr(e.left), self.expr(e.right)
            if a != b or a == "bool":
                self.fail(e, f"{ast.unparse(e)}: both operands of one numeric type (got {a}, {b})")
            if isinstance(e.op, ast.Div) and a != "float":
                self.fail(e, "/ is between floats")
            return a
        if isinstance(e, ast.UnaryOp):
            kind = self.expr(e.operand)
            if isinstance(e.op, ast.USub) and kind in ("float", "int"):
                return kind
            if isinstance(e.op, ast.Not) and kind == "bool":
                return "bool"
            self.fail(e, f"{ast.unparse(e)}: - of a number or not of a bool")
        if isinstance(e, ast.Compare):
            if len(e.ops) != 1 or type(e.ops[0]) not in _COMPARE_C:
                self.fail(e, "one comparison at a time")
            a, b = self.expr(e.left), self.expr(e.comparators[0])
            if a != b or a == "bool":
                self.fail(e, f"{ast.unparse(e)}: compares two numbers of one type")
            return "bool"
        if isinstance(e, ast.BoolOp):
            if any(self.expr(v) != "bool" for v in e.values):
                self.fail(e, "and / or join bools")
            return "bool"
        if isinstance(e, ast.Call):
            if not isinstance(e.func, ast.Name) or e.keywords or len(e.args) != 1:
                self.fail(e, "a call is sqrt, cos, sin or atan of a float, abs(x), float(i) "
                          "or int(x)")
            kind, name = self.expr(e.args[0]), e.func.id
            if name in _REAL_FUNCTIONS and kind == "float":
                return "float"
            if name == "abs" and kind in ("float", "int"):
                return kind
            if name == "float" and kind == "int":
                return "float"
            if name == "int" and kind == "float":
                return "int"
            self.fail(e, f"{name}({kind}) is outside the subset")
        self.fail(e, f"{type(e).__name__} is outside the subset")


def _kind(e, types) -> str:
    """The type of an expression already checked."""
    if isinstance(e, ast.Constant):
        return type(e.value).__name__
    if isinstance(e, ast.Name):
        return types[e.id]
    if isinstance(e, ast.Subscript):
        return ARRAYS[types[e.value.id]]
    if isinstance(e, (ast.Compare, ast.BoolOp)):
        return "bool"
    if isinstance(e, ast.UnaryOp):
        return _kind(e.operand, types)
    if isinstance(e, ast.BinOp):
        return _kind(e.left, types)
    if e.func.id in ("float", "int"):
        return e.func.id
    return _kind(e.args[0], types)


@dataclass(frozen=True)
class _Spelling:
    """How a target language writes what the subset's expressions do."""

    true: str
    false: str
    real: object  # float -> its literal
    binops: dict
    compares: dict
    conj: str
    disj: str
    neg: str
    negation: str
    to_real: str  # a format of the int -> float conversion
    to_int: str  # and of float -> int, toward zero
    abs_real: str
    abs_int: str
    functions: int  # which name of _REAL_FUNCTIONS's


_C = _Spelling("1", "0", repr, _BINOPS, _COMPARE_C, " && ", " || ", "-", "!", "((double){})",
               "((int){})", "fabs", "abs", 0)
_ST = _Spelling("TRUE", "FALSE", st_real, _BINOPS, _COMPARE_ST, " AND ", " OR ", "-", "NOT ",
                "DINT_TO_LREAL({})", "TRUNC({})", "ABS", "ABS", 1)


def _expr(e, types, sp: _Spelling, rows=None) -> str:
    """An expression, fully parenthesised, in ``sp``'s language (``rows``: ST's constant
    tables laid out in rows)."""
    ex = lambda x: _expr(x, types, sp, rows)  # noqa: E731
    if isinstance(e, ast.Constant):
        if type(e.value) is bool:
            return sp.true if e.value else sp.false
        return sp.real(e.value) if type(e.value) is float else str(e.value)
    if isinstance(e, ast.Name):
        return e.id
    if isinstance(e, ast.Subscript):
        return _element(e, ex, rows)
    if isinstance(e, ast.BinOp):
        return f"({ex(e.left)} {sp.binops[type(e.op)]} {ex(e.right)})"
    if isinstance(e, ast.UnaryOp):
        return f"({sp.neg if isinstance(e.op, ast.USub) else sp.negation}{ex(e.operand)})"
    if isinstance(e, ast.Compare):
        return f"({ex(e.left)} {sp.compares[type(e.ops[0])]} {ex(e.comparators[0])})"
    if isinstance(e, ast.BoolOp):
        return "(" + (sp.conj if isinstance(e.op, ast.And) else sp.disj).join(map(ex, e.values)) + ")"
    name, arg = e.func.id, ex(e.args[0])
    if name == "float":
        return sp.to_real.format(arg)
    if name == "int":
        return sp.to_int.format(arg)
    if name == "abs":
        return f"{sp.abs_real if _kind(e.args[0], types) == 'float' else sp.abs_int}({arg})"
    return f"{_REAL_FUNCTIONS[name][sp.functions]}({arg})"


def _element(e, ex, rows) -> str:
    """An array element; of an ST constant table laid out in rows (quicker for a PLC's
    compiler, and blark, to read than one long list), its row and column."""
    index = ex(e.slice)
    row = (rows or {}).get(e.value.id)
    if row is None:
        return f"{e.value.id}[{index}]"
    return f"{e.value.id}[{index} / {row}][{index} MOD {row}]"


def _c_expr(e, types) -> str:
    return _expr(e, types, _C)


def _st_expr(e, types, rows=None) -> str:
    return _expr(e, types, _ST, rows)


def _c_block(stmts, types, depth, ends) -> list:
    pad = "    " * depth
    out = []
    for s in stmts:
        if isinstance(s, ast.Assign):
            out.append(f"{pad}{_c_target(s.targets[0], types)} = {_c_expr(s.value, types)};")
        elif isinstance(s, ast.AugAssign):
            t = _c_target(s.target, types)
            out.append(f"{pad}{t} = ({t} {_AUG[type(s.op)]} {_c_expr(s.value, types)});")
        elif isinstance(s, ast.If):
            out.append(f"{pad}if ({_c_expr(s.test, types)}) {{")
            out += _c_block(s.body, types, depth + 1, ends)
            if s.orelse:
                out.append(f"{pad}}} else {{")
                out += _c_block(s.orelse, types, depth + 1, ends)
            out.append(f"{pad}}}")
        elif isinstance(s, ast.For):
            args = [_c_expr(a, types) for a in s.iter.args]
            lo, hi = ("0", args[0]) if len(args) == 1 else args[:2]
            step = args[2] if len(args) == 3 else "1"
            i, end = s.target.id, f"end_{len(ends)}"
            ends.append(end)
            out.append(f"{pad}{end} = {hi};")
            out.append(f"{pad}for ({i} = {lo}; {i} < {end}; {i} += {step}) {{")
            out += _c_block(s.body, types, depth + 1, ends)
            out.append(f"{pad}}}")
        else:
            out.append(f"{pad}return" + (f" {_c_expr(s.value, types)};" if s.value is not None else ";"))
    return out


def _c_target(t, types) -> str:
    return t.id if isinstance(t, ast.Name) else f"{t.value.id}[{_c_expr(t.slice, types)}]"


def to_c(kernel: Kernel, prefix: str = "static ") -> str:
    """The kernel as one C99 function.

    Parameters
    ----------
    kernel : Kernel
    prefix : str
        Written before the definition (``"static "``: local to its file).

    Returns
    -------
    str
        The definition; it needs ``<math.h>`` (and ``<stdlib.h>`` for an int ``abs``).
    """
    types = kernel.types
    params = []
    for name, kind in kernel.params:
        if kind in ARRAYS:
            const = "" if name in kernel.written else "const "
            params.append(f"{const}{_C_ELEMENTS[kind]} *{name}")
        else:
            params.append(f"{_C_TYPES[kind]} {name}")
    ends: list = []
    body = _c_block(kernel.body, types, 1, ends)
    decls = [f"    {_C_TYPES[kind]} {name} = 0;" for name, kind in kernel.local_types]
    decls += [f"    int {end} = 0;" for end in ends]
    ret = _C_TYPES[kernel.returns] if kernel.returns else "void"
    head = f"{prefix}{ret} {kernel.name}({', '.join(params) or 'void'})"
    text = kernel.doc.replace("*/", "* /")
    doc = f"/* {text} (from antisway's one source) */\n" if text else ""
    return doc + head + "\n{\n" + "\n".join(decls + body) + "\n}\n"


def _st_block(stmts, types, name, depth, rows=None) -> list:
    pad = "    " * depth
    ex = lambda e: _st_expr(e, types, rows)  # noqa: E731
    out = []
    for s in stmts:
        if isinstance(s, ast.Assign):
            out.append(f"{pad}{_st_target(s.targets[0], types, rows)} := {ex(s.value)};")
        elif isinstance(s, ast.AugAssign):
            t = _st_target(s.target, types, rows)
            out.append(f"{pad}{t} := ({t} {_AUG[type(s.op)]} {ex(s.value)});")
        elif isinstance(s, ast.If):
            out.append(f"{pad}IF {ex(s.test)} THEN")
            out += _st_block(s.body, types, name, depth + 1, rows)
            orelse = s.orelse
            while len(orelse) == 1 and isinstance(orelse[0], ast.If):
                out.append(f"{pad}ELSIF {ex(orelse[0].test)} THEN")
                out += _st_block(orelse[0].body, types, name, depth + 1, rows)
                orelse = orelse[0].orelse
            if orelse:
                out.append(f"{pad}ELSE")
                out += _st_block(orelse, types, name, depth + 1, rows)
            out.append(f"{pad}END_IF;")
        elif isinstance(s, ast.For):
            args = [ex(a) for a in s.iter.args]
            lo, hi = ("0", args[0]) if len(args) == 1 else args[:2]
            step = f" BY {args[2]}" if len(args) == 3 else ""
            out.append(f"{pad}FOR {s.target.id} := {lo} TO ({hi} - 1){step} DO")
            out += _st_block(s.body, types, name, depth + 1, rows)
            out.append(f"{pad}END_FOR;")
        else:
            if s.value is not None:
                out.append(f"{pad}{name} := {ex(s.value)};")
            out.append(f"{pad}RETURN;")
    return out


def _st_target(t, types, rows=None) -> str:
    if isinstance(t, ast.Name):
        return t.id
    if (rows or {}).get(t.value.id) is not None:
        raise SubsetError(f"{t.value.id} is a constant table: a kernel does not write it")
    return f"{t.value.id}[{_st_expr(t.slice, types, rows)}]"


def to_st(kernel: Kernel, sizes: dict, comment: str = "", *, name: str | None = None,
          constants: dict | None = None, scratch=()) -> StPou:
    """The kernel as one Structured Text ``FUNCTION``.

    Parameters
    ----------
    kernel : Kernel
    sizes : dict
        Each array parameter's length (its ST type is ``ARRAY[0..n-1]``).
    comment : str
        Written above the function (default: the docstring's first line).
    name : str, optional
        The function's name in ST (default the kernel's); it names the result too.
    constants : dict, optional
        Array parameters given as the function's own constant tables instead: name ->
        ``(values, row)``, laid out in rows of ``row`` (1: one flat list). They leave the
        function's interface (a PLC passes no constant by reference).
    scratch : iterable of str
        Array parameters that are only the kernel's work space: the function's own
        variables, out of its interface.

    Returns
    -------
    StPou
        Scalars are ``VAR_INPUT``, arrays ``VAR_IN_OUT`` (passed by reference, as in C),
        locals ``VAR``. A kernel without a result returns ``BOOL`` ``TRUE``.
    """
    types = kernel.types
    constants, scratch = dict(constants or {}), set(scratch)
    fn = name or kernel.name
    inputs, inouts, own, tables, rows = [], [], [], [], {}
    for pname, kind in kernel.params:
        if kind not in ARRAYS:
            inputs.append(StVar(pname, _ST_TYPES[kind]))
            continue
        elem = _ST_ELEMENTS[kind]
        if pname in constants:
            if pname in kernel.written:
                raise SubsetError(f"{kernel.name} writes {pname}: it cannot be a constant table")
            values, row = constants[pname]
            flat = list(values)
            if int(row) > 1:
                if len(flat) % int(row):
                    raise SubsetError(f"{pname}: {len(flat)} values do not fill rows of {row}")
                rows[pname] = int(row)
                tables.append(StVar(pname, elem, ((0, len(flat) // int(row) - 1), (0, int(row) - 1)),
                                    flat, nested=True))
            else:
                tables.append(StVar(pname, elem, ((0, len(flat) - 1),), flat))
            continue
        if pname not in sizes or int(sizes[pname]) < 1:
            raise SubsetError(f"{kernel.name}: give the length of array {pname}")
        var = StVar(pname, elem, dims=((0, int(sizes[pname]) - 1),))
        (own if pname in scratch else inouts).append(var)
    unknown = (set(constants) | scratch) - {p for p, kind in kernel.params if kind in ARRAYS}
    if unknown:
        raise SubsetError(f"{kernel.name} has no array parameter {', '.join(sorted(unknown))}")
    local = tuple(own) + tuple(StVar(v, _ST_TYPES[kind]) for v, kind in kernel.local_types)
    body = _st_block(kernel.body, types, fn, 1, rows)
    if kernel.returns is None:
        body = [f"    {fn} := TRUE;", *body]
    return StPou("FUNCTION", fn, {"VAR_INPUT": tuple(inputs), "VAR_IN_OUT": tuple(inouts),
                                  "VAR": local, "VAR CONSTANT": tuple(tables)},
                 "\n".join(body) + "\n",
                 returns=_ST_TYPES[kernel.returns] if kernel.returns else "BOOL",
                 comment=comment or kernel.doc)
