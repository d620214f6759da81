"""The Structured Text evaluator's own rules (``st_eval.py``), pinned against IEC 61131-3
by hand-worked values, and each proven to catch a copy of the evaluator with that rule
broken."""
import math

import pytest

from st_eval import LIFT_MIN, Program, Rules, StError, lift_tables


def _run(body, decls, rules=Rules, **inputs):
    text = f"FUNCTION_BLOCK FB_T\nVAR\n{decls}\nEND_VAR\n{body}\nEND_FUNCTION_BLOCK\n"
    fb = Program(text, rules=rules).instance("FB_T")
    return fb(**inputs)


def check_lreal_arithmetic(rules):
    fb = _run("A := 0.1 + 0.2; B := 1.0 / 3.0; C := 1.0E308 * 10.0; D := -0.0;",
              "A : LREAL; B : LREAL; C : LREAL; D : LREAL;", rules)
    assert fb["A"] == 0.30000000000000004  # IEEE double, not decimal
    assert fb["B"] == 0.3333333333333333 and fb["C"] == math.inf
    assert math.copysign(1.0, fb["D"]) == -1.0
    fb = _run("Lt := X < 1.0; Ge := X >= 1.0; Ne := X <> X; Eq := X = X;",
              "X : LREAL; Lt : BOOL; Ge : BOOL; Ne : BOOL; Eq : BOOL;", rules, X=math.nan)
    assert (fb["Lt"], fb["Ge"], fb["Ne"], fb["Eq"]) == (False, False, True, False)


def check_integer_division(rules):
    # IEC 61131-3: integer division truncates toward zero; MOD takes the dividend's sign
    fb = _run("A := -7 / 2; B := 7 / -2; C := -7 MOD 3; D := 7 MOD -3; E := -7 MOD -3; "
              "F := 7 MOD 3; G := -6 / 3;",
              "A : DINT; B : DINT; C : DINT; D : DINT; E : DINT; F : DINT; G : DINT;", rules)
    assert [fb[n] for n in "ABCDEFG"] == [-3, -3, -1, 1, -1, 1, -2]


def check_array_bounds(rules):
    decls = "V : ARRAY[1..3] OF LREAL := [1.0, 2.0, 3.0]; X : LREAL; I : DINT;"
    assert _run("X := V[I];", decls, rules, I=1)["X"] == 1.0  # a lower bound of 1
    assert _run("X := V[I];", decls, rules, I=3)["X"] == 3.0
    for bad in (0, 4, -1):
        with pytest.raises(StError, match="outside"):
            _run("X := V[I];", decls, rules, I=bad)
    with pytest.raises(StError, match="outside"):
        _run("V[I] := 5.0;", decls, rules, I=4)
    two = "W : ARRAY[0..1, 0..2] OF LREAL := [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]; X : LREAL;"
    assert _run("X := W[1, 0];", two, rules)["X"] == 4.0  # row-major
    with pytest.raises(StError, match="outside"):
        _run("X := W[0, 3];", two, rules)


def check_for_bounds(rules):
    decls = "I : DINT; N : DINT; Count : DINT; Last : DINT;"
    # the end bound is read once, on entry, and is inclusive
    fb = _run("N := 3; Count := 0; FOR I := 1 TO N DO N := N + 1; Count := Count + 1; "
              "Last := I; END_FOR;", decls, rules)
    assert fb["Count"] == 3 and fb["Last"] == 3
    fb = _run("Count := 0; FOR I := 5 TO 1 DO Count := Count + 1; END_FOR;", decls, rules)
    assert fb["Count"] == 0
    fb = _run("Count := 0; FOR I := 5 TO 1 BY -2 DO Count := Count * 10 + I; END_FOR;",
              decls, rules)
    assert fb["Count"] == 531


def check_real_to_int(rules):
    decls = "X : LREAL; R : DINT; T : LINT;"
    # LREAL_TO_DINT rounds to nearest, ties to even (IEC 61131-3 Table 22 b); TRUNC toward 0
    for x, rounded, truncated in ((1.6, 2, 1), (-1.6, -2, -1), (1.5, 2, 1), (-1.5, -2, -1),
                                  (2.5, 2, 2), (-2.5, -2, -2), (1.4, 1, 1), (-1.4, -1, -1)):
        fb = _run("R := LREAL_TO_DINT(X); T := TRUNC_LINT(X);", decls, rules, X=x)
        assert (fb["R"], fb["T"]) == (rounded, truncated), x


def check_calls(rules):
    # a function: VAR_INPUT by value, a scalar VAR_IN_OUT's new value back in the caller's
    # variable; a function block instance keeps its variables between calls
    text = """FUNCTION Bump : LREAL
VAR_IN_OUT
    S : LREAL;
END_VAR
VAR_INPUT
    Add : LREAL;
END_VAR
S := S + Add;
Add := 0.0;
Bump := S * 2.0;
END_FUNCTION
FUNCTION_BLOCK FB_Count
VAR_INPUT
    Step : LREAL;
END_VAR
VAR_OUTPUT
    Total : LREAL;
END_VAR
Total := Total + Step;
END_FUNCTION_BLOCK
FUNCTION_BLOCK FB_T
VAR
    C : FB_Count;
    X : LREAL := 1.0;
    D : LREAL := 5.0;
    Y : LREAL;
    Z : LREAL;
END_VAR
Y := Bump(S := X, Add := D);
C(Step := D);
C(Step := 2.0);
Z := C.Total;
END_FUNCTION_BLOCK
"""
    fb = Program(text, rules=rules).instance("FB_T")()
    assert (fb["X"], fb["D"], fb["Y"], fb["Z"]) == (6.0, 5.0, 12.0, 7.0)
    assert fb()["Z"] == 14.0  # the instance kept its total


def check_bits_and_nesting(rules):
    fb = _run("St := St OR 16#20; A := (St AND 16#8000) <> 0; B := (St AND 16#20) <> 0;",
              "St : DWORD := 16#8001; A : BOOL; B : BOOL;", rules)
    assert (fb["St"], fb["A"], fb["B"]) == (0x8021, True, True)
    nested = ("T : ARRAY[0..1] OF ARRAY[0..2] OF LREAL := [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]; "
              "X : LREAL; I : DINT; J : DINT;")
    got = [_run("X := T[I][J];", nested, rules, I=i, J=j)["X"] for i in range(2) for j in range(3)]
    assert got == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]  # the outer index first
    with pytest.raises(StError, match="levels"):  # one bracket per level
        _run("X := T[1, 2];", nested, rules)


CHECKS = {"lreal": check_lreal_arithmetic, "division": check_integer_division,
          "bounds": check_array_bounds, "for": check_for_bounds, "conversion": check_real_to_int,
          "calls": check_calls, "bits": check_bits_and_nesting}


@pytest.mark.parametrize("name", sorted(CHECKS))
def test_the_evaluator_keeps_the_subset_s_rules(name):
    CHECKS[name](Rules)


class _FloorMod(Rules):
    int_mod = staticmethod(lambda a, b: a % b)  # Python's: the divisor's sign


class _FloorDiv(Rules):
    int_div = staticmethod(lambda a, b: a // b)
    int_mod = staticmethod(lambda a, b: a - (a // b) * b)


class _UncheckedBounds(Rules):
    check_bounds = False


class _BoundEachPass(Rules):
    for_bound_once = False


class _RoundHalfUp(Rules):
    to_int = staticmethod(lambda x: math.floor(x + 0.5))


class _TruncDown(Rules):
    trunc = staticmethod(lambda x: math.floor(x))


class _NoCopyBack(Rules):
    copy_back_inouts = False


class _FlatNesting(Rules):
    check_levels = False



BROKEN = [("division", _FloorMod), ("division", _FloorDiv), ("bounds", _UncheckedBounds),
          ("for", _BoundEachPass), ("conversion", _RoundHalfUp), ("conversion", _TruncDown),
          ("calls", _NoCopyBack), ("bits", _FlatNesting)]


@pytest.mark.parametrize("name, broken", BROKEN, ids=[b.__name__ for _, b in BROKEN])
def test_a_broken_rule_fails_its_check(name, broken):
    with pytest.raises((AssertionError, StError, pytest.fail.Exception)):  # wrong, or endless
        CHECKS[name](broken)


def test_a_broken_lreal_rule_fails_its_check(monkeypatch):
    # LREAL arithmetic is Python's float; break it in a copy of the binary operator
    from st_eval import Frame
    real = Frame._binary

    def rounded(self, op, a, b):
        out = real(self, op, a, b)
        return round(out, 12) if isinstance(out, float) and math.isfinite(out) else out
    monkeypatch.setattr(Frame, "_binary", rounded)
    with pytest.raises(AssertionError):
        check_lreal_arithmetic(Rules)


def test_the_evaluator_refuses_what_the_subset_leaves_undefined():
    for body, decls, match in (
            ("X := 1.0 + I;", "X : LREAL; I : DINT;", "mixes an integer and an LREAL"),
            ("I := 2147483647 + 1;", "I : DINT;", "outside DINT's range"),
            ("I := 1 / 0;", "I : DINT;", "division by zero"),
            ("X := 1.0 / 0.0;", "X : LREAL;", "division by zero"),
            ("I := 3 MOD 0;", "I : DINT;", "MOD by zero"),
            ("IF I THEN I := 1; END_IF;", "I : DINT;", "must be a BOOL"),
            ("X := SQRT(-1.0);", "X : LREAL;", "SQRT of a negative")):
        with pytest.raises(StError, match=match):
            _run(body, decls)


def _table(values, kind="LREAL", size=None):
    size = len(values) if size is None else size
    literals = ", ".join(repr(float(v)).upper() if kind == "LREAL" else str(int(v)) for v in values)
    return f"V : ARRAY[0..{size - 1}] OF {kind} := [{literals}]; X : {kind}; I : DINT;"


def test_a_long_table_is_read_as_written():
    """A table of more than LIFT_MIN literals (lifted out of blark's parse): every element
    reads back as the list that was written, for an LREAL and an INT table."""
    reals = [math.sin(0.37 * k) * 10.0 ** (k % 7 - 3) for k in range(LIFT_MIN + 9)]
    ints = [(-1) ** k * (k * 977 % 32000) for k in range(LIFT_MIN + 9)]
    assert len(lift_tables(_table(reals))[1]) == 1  # it was lifted
    for values, kind in ((reals, "LREAL"), (ints, "INT")):
        text = (f"FUNCTION_BLOCK FB_T\nVAR\n{_table(values, kind)}\nEND_VAR\nX := V[I];\n"
                "END_FUNCTION_BLOCK\n")
        fb = Program(text).instance("FB_T")
        assert [fb(I=i)["X"] for i in range(len(values))] == values


def test_a_long_table_is_checked_as_blark_would():
    """The lift reads plain decimal literals only, as the generated code writes them:
    anything else in a long table (a malformed number, a name, an exponent without a
    fraction, an expression, another radix; blark takes all but the first) is refused, not
    guessed; and a table longer than its array is refused, as on blark's path."""
    values = list(range(LIFT_MIN + 1))
    for bad in ("1.0.0", "NAN", "1E5", "2.0 * 3.0", "16#FF"):
        decls = _table(values, "DINT").replace(", 7,", f", {bad},")
        with pytest.raises(StError, match="not a literal"):
            _run("X := V[0];", decls)
    with pytest.raises(StError, match="initial values for"):
        _run("X := V[0];", _table(values, "DINT", size=len(values) - 1))
