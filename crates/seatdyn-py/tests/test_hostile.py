"""A hostile corpus against the Python module (issue 29): every public function with
0, negative, NaN, inf, 1e308 and tiny values, empty and wrongly shaped arrays, unknown
and empty names, and absurd work sizes. Each group of cases runs in a child
interpreter under a 120 s limit and a 4 GB address-space limit, so that a crash or a
hang is counted rather than taking pytest with it.

Outcomes per case: "ok" (returned, every number finite), "refused" (a SeatdynError
other than InternalError), "type" (TypeError/OverflowError: a value of the wrong
Python type, refused by the argument conversion), and the defects: "nan" (returned a
non-finite number silently), "internal" (InternalError: a caught panic), "other" (any
other exception), a crash or a hang of the child.
"""

import functools
import json
import resource
import subprocess
import sys
import textwrap

import pytest

from helpers import MODELS, REPO

HOSTILE = ["0", "-1", "float('nan')", "float('inf')", "1e308", "1e-300"]
ARRAYS = {
    "empty": "np.array([])",
    "nan": "np.full(1024, np.nan)",
    "inf": "np.full(1024, np.inf)",
    "huge": "np.full(1024, 1e308)",
    "2-D": "np.ones((4, 4))",
    "scalar": "np.float64(1.0)",
    "strings": "np.array(['a', 'b'])",
    "one sample": "np.ones(1)",
}
NAMES = ["''", "'nosuch'", "'a,b \"q\"'", "' '"]

SEAT = MODELS / "suspension-seat.toml"
DUFFING = MODELS / "duffing.toml"


def spectral_cases():
    cases = []
    for f in ["welch(x, 100.0)", "csd(x, x, 100.0)", "coherence(x, x, 100.0)", "transmissibility(x, x, 100.0)"]:
        for label, a in ARRAYS.items():
            cases.append((f"{f} x={label}", f"seatdyn.{f.replace('x', a)}"))
        for v in HOSTILE:
            cases.append((f"{f} fs={v}", f"seatdyn.{f.replace('100.0', v).replace('x', 'good')}"))
        for v in ["0", "-1", "10**12", "1"]:
            cases.append((f"{f} nperseg={v}", f"seatdyn.{f.replace('x', 'good')[:-1]}, nperseg={v})"))
    cases += [
        ("transmissibility of a zero input", "seatdyn.transmissibility(np.zeros(4096), good, 100.0)"),
        ("transmissibility of a zero output", "seatdyn.transmissibility(good, np.zeros(4096), 100.0)"),
        ("transmissibility H2 of a zero input", "seatdyn.transmissibility(np.zeros(4096), good, 100.0, estimator='h2')"),
        ("transmissibility of a constant input", "seatdyn.transmissibility(np.ones(4096), good, 100.0)"),
        ("transmissibility estimator ''", "seatdyn.transmissibility(good, good, 100.0, estimator='')"),
        ("transmissibility lengths differ", "seatdyn.transmissibility(good, good[:100], 100.0)"),
    ]
    for name in NAMES + ["'Wz'"]:
        cases.append((f"weighting name={name}", f"seatdyn.weighting({name}, [1.0, 2.0])"))
    for label, a in ARRAYS.items():
        cases.append((f"weighting f={label}", f"seatdyn.weighting('Wk', {a})"))
        cases.append((f"comfort a={label}", f"seatdyn.comfort({a}, 256.0)"))
    for v in HOSTILE:
        cases += [
            (f"weighting f={v}", f"seatdyn.weighting('Wk', [{v}])"),
            (f"comfort fs={v}", f"seatdyn.comfort(good, {v})"),
            (f"comfort k={v}", f"seatdyn.comfort(good, 256.0, k={v})"),
            (f"comfort tau={v}", f"seatdyn.comfort(good, 256.0, method='running', tau={v})"),
        ]
    cases += [
        ("comfort of zeros", "seatdyn.comfort(np.zeros(4096), 256.0)"),
        ("comfort weighting ''", "seatdyn.comfort(good, 256.0, weighting='')"),
        ("comfort method bogus", "seatdyn.comfort(good, 256.0, method='bogus')"),
        ("comfort reference short", "seatdyn.comfort(good, 256.0, reference=good[:10])"),
    ]
    return cases


def model_cases():
    cases = [
        ("load a missing file", "seatdyn.Model.load('/nonexistent/model.toml')"),
        ("load ''", "seatdyn.Model.load('')"),
        ("from_str ''", "seatdyn.Model.from_str('')"),
        ("from_str an empty node name", "seatdyn.Model.from_str('[model]\\nname=\"x\"\\n[nodes.\"\"]\\nmass=1.0\\n')"),
        ("from_str nothing free", "seatdyn.Model.from_str('[model]\\nname=\"x\"\\n[nodes.a]\\nkind=\"fixed\"\\n')"),
    ]
    for name in NAMES + ["'x2.nosuch'", "'x2'"]:
        cases.append((f"set {name}", f"seat.copy().set({name}, 1.0)"))
        cases.append((f"frf input={name}", f"seat.frf({name}, 'x2')"))
        cases.append((f"frf output={name}", f"seat.frf('base', {name})"))
        cases.append((f"run[{name}]", f"seat.simulate(duration=0.5)[{name}]"))
        cases.append((f"linearize inputs=[{name}]", f"seat.linearize([{name}], ['x2.x'])"))
        cases.append((f"simulate inputs={{{name}: ...}}", f"seat.simulate(duration=0.5, inputs={{{name}: good}})"))
    for v in HOSTILE:
        cases += [
            (f"set x2.mass={v}", f"seat.copy().set('x2.mass', {v})"),
            (f"simulate duration={v}", f"seat.simulate(duration={v})"),
            (f"simulate fs={v}", f"seat.simulate(duration=0.5, fs={v})"),
            (f"simulate rtol={v}", f"seat.simulate(duration=0.5, rtol={v})"),
            (f"simulate atol={v}", f"seat.simulate(duration=0.5, atol={v})"),
            (f"frf frequencies=[{v}]", f"seat.frf('base', 'x2', frequencies=[{v}])"),
        ]
    cases += [
        ("simulate max_steps=0", "seat.simulate(duration=0.5, max_steps=0)"),
        ("simulate method ''", "seat.simulate(duration=0.5, method='')"),
        ("frf kind bogus", "seat.frf('base', 'x2', kind='bogus')"),
        ("frf frequencies=[]", "seat.frf('base', 'x2', frequencies=[])"),
    ]
    for label, a in ARRAYS.items():
        cases.append((f"frf frequencies={label}", f"seat.frf('base', 'x2', frequencies={a})"))
    return cases


def stepper_cases():
    prologue = "s = seatdyn.Stepper(inputs_model); "
    cases = []
    for name in NAMES:
        cases.append((f"set_input {name}", prologue + f"s.set_input({name}, 1.0)"))
        cases.append((f"stepper[{name}]", prologue + f"s[{name}]"))
        cases.append((f"set_input on a model without inputs {name}", f"seatdyn.Stepper(seat).set_input({name}, 1.0)"))
    for v in HOSTILE:
        cases.append((f"step {v}", prologue + f"s.step({v}); s.outputs()"))
        cases.append((f"set_input value={v}", prologue + f"s.set_input('floor_motion', {v}); s.step(0.01); s.outputs()"))
    return cases


def dynamics_cases():
    cases = []
    for v in HOSTILE:
        cases += [
            (f"lyapunov period={v}", f"seatdyn.lyapunov(duffing, periods=5, transient=5, period={v})"),
            (f"lyapunov rtol={v}", f"seatdyn.lyapunov(duffing, periods=5, transient=5, rtol={v})"),
            (f"poincare phase={v}", f"seatdyn.poincare(duffing, 'mass', points=5, transient=5, phase={v})"),
            (f"bifurcation values=[{v}]", f"seatdyn.bifurcation(duffing, 'forcing.amplitude', [{v}], 'mass', samples=4, transient=5)"),
        ]
    for n in ["0", "1", "10**9", "2**64 - 1"]:
        cases += [
            (f"lyapunov periods={n}", f"seatdyn.lyapunov(duffing, periods={n}, transient=5)"),
            (f"lyapunov transient={n}", f"seatdyn.lyapunov(duffing, periods=5, transient={n})"),
            (f"lyapunov exponents={n}", f"seatdyn.lyapunov(duffing, periods=5, transient=5, exponents={n})"),
            (f"poincare points={n}", f"seatdyn.poincare(duffing, 'mass', points={n}, transient=5)"),
            (f"bifurcation samples={n}", f"seatdyn.bifurcation(duffing, 'forcing.amplitude', [0.2, 0.3], 'mass', samples={n}, transient=5)"),
            (f"bifurcation transient={n}", f"seatdyn.bifurcation(duffing, 'forcing.amplitude', [0.2, 0.3], 'mass', samples=4, transient={n})"),
            (f"periodic_orbit period_k={n}", f"seatdyn.periodic_orbit(duffing, period_k={n}, transient=5)"),
            (f"periodic_orbit transient={n}", f"seatdyn.periodic_orbit(duffing, transient={n})"),
        ]
    for name in NAMES:
        cases += [
            (f"poincare channel={name}", f"seatdyn.poincare(duffing, {name}, points=5, transient=5)"),
            (f"bifurcation param={name}", f"seatdyn.bifurcation(duffing, {name}, [0.2], 'mass', samples=4, transient=5)"),
            (f"bifurcation start={name}", f"seatdyn.bifurcation(duffing, 'forcing.amplitude', [0.2], 'mass', start={name}, samples=4, transient=5)"),
            (f"continuation param={name}", f"seatdyn.continuation(duffing, {name}, (0.25, 0.26), max_points=5, transient=5)"),
        ]
    for label, a in ARRAYS.items():
        cases.append((f"bifurcation values={label}", f"seatdyn.bifurcation(duffing, 'forcing.amplitude', {a}, 'mass', samples=4, transient=5)"))
        cases.append((f"periodic_orbit guess={label}", f"seatdyn.periodic_orbit(duffing, guess={a}, transient=5)"))
    return cases


def sweep_cases():
    cases = [
        ("grid of nothing", "seatdyn.grid({})"),
        ("grid of no levels", "seatdyn.grid({'x2.mass': []})"),
        ("grid of NaN", "seatdyn.grid({'x2.mass': [float('nan')]})"),
        ("latin_hypercube n=0", "seatdyn.latin_hypercube({'x2.mass': (1.0, 2.0)}, 0)"),
        ("latin_hypercube n=10**12", "seatdyn.latin_hypercube({'x2.mass': (1.0, 2.0)}, 10**12)"),
        ("latin_hypercube reversed", "seatdyn.latin_hypercube({'x2.mass': (2.0, 1.0)}, 4)"),
        ("latin_hypercube inf", "seatdyn.latin_hypercube({'x2.mass': (1.0, float('inf'))}, 4)"),
        ("point_seed -1", "seatdyn.point_seed(-1, 0)"),
        ("sweep unknown path", "seatdyn.sweep(seat, {'nosuch.k': [1.0]}, options={'duration': 0.5})"),
        ("sweep empty path", "seatdyn.sweep(seat, {'': [1.0]}, options={'duration': 0.5})"),
        ("sweep unknown task", "seatdyn.sweep(seat, {'x2.mass': [1.0]}, task='bogus')"),
        ("sweep NaN level", "seatdyn.sweep(seat, {'x2.mass': [float('nan')]}, options={'duration': 0.5})"),
        ("sweep duration 0", "seatdyn.sweep(seat, {'x2.mass': [50.0]}, options={'duration': 0.0})"),
        ("sweep lyapunov huge", "seatdyn.sweep(duffing, {'forcing.amplitude': [0.2]}, task='lyapunov', options={'periods': 10**9})"),
        ("sweep chunk_size 0", "seatdyn.sweep(seat, {'x2.mass': [50.0]}, options={'duration': 0.5}, chunk_size=0)"),
    ]
    return cases


CHILD = textwrap.dedent(
    """
    import ast, json, math, sys, time
    import numpy as np
    import seatdyn
    from seatdyn.errors import InternalError, SeatdynError

    seat = seatdyn.Model.load({seat!r})
    duffing = seatdyn.Model.load({duffing!r})
    inputs_model = seatdyn.Model.from_str(
        open({one_dof!r}).read().split('signal = "random"')[0] + 'signal = "input"\\n[output]\\nfs = 256.0\\n',
        name="one-dof.toml", dir={one_dof_dir!r})
    good = np.sin(np.linspace(0.0, 200.0, 4096)) + 0.1 * np.cos(np.linspace(0.0, 1234.0, 4096))

    def finite(v):
        if isinstance(v, (bool, str, type(None))):
            return True
        if isinstance(v, (int, float, complex, np.number)):
            return bool(np.isfinite(v))
        if isinstance(v, np.ndarray):
            return v.dtype.kind not in "fc" or bool(np.isfinite(v).all())
        if isinstance(v, dict):
            return all(finite(x) for x in v.values())
        if isinstance(v, (list, tuple)):
            return all(finite(x) for x in v)
        if hasattr(v, "channels") and hasattr(v, "t"):  # a Run
            return all(finite(v[c]) for c in v.channels)
        return True

    def run(code):
        # Statements, then the value of the last expression.
        tree = ast.parse(code)
        last = tree.body.pop() if tree.body and isinstance(tree.body[-1], ast.Expr) else None
        scope = dict(globals())
        exec(compile(tree, "<case>", "exec"), scope)
        return eval(compile(ast.Expression(last.value), "<case>", "eval"), scope) if last else None

    for label, code in json.loads(sys.argv[1]):
        started = time.monotonic()
        try:
            r = run(code)
            outcome = "ok" if finite(r) else "nan"
            message = ""
        except InternalError as e:
            outcome, message = "internal", str(e)
        except SeatdynError as e:
            outcome, message = "refused", str(e)
        except (TypeError, OverflowError) as e:
            outcome, message = "type", str(e)
        except Exception as e:
            outcome, message = "other", f"{{type(e).__name__}}: {{e}}"
        print(json.dumps([label, outcome, message[:300], time.monotonic() - started]), flush=True)
    """
)

GROUPS = {
    "spectral": spectral_cases,
    "model": model_cases,
    "stepper": stepper_cases,
    "dynamics": dynamics_cases,
    "sweep": sweep_cases,
}


def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (4 * 1024**3, 4 * 1024**3))


@functools.lru_cache(maxsize=None)
def run_group(name):
    cases = GROUPS[name]()
    one_dof = REPO / "examples/identify/one-dof.toml"
    code = CHILD.format(seat=str(SEAT), duffing=str(DUFFING), one_dof=str(one_dof), one_dof_dir=str(one_dof.parent))
    r = subprocess.run(
        [sys.executable, "-c", code, json.dumps(cases)],
        capture_output=True,
        text=True,
        timeout=120,
        preexec_fn=limit_memory,
    )
    results = [json.loads(line) for line in r.stdout.splitlines() if line.startswith("[")]
    return cases, results, r


@pytest.mark.parametrize("group", sorted(GROUPS))
def test_hostile_python_inputs_never_crash_hang_or_give_silent_nan(group):
    cases, results, r = run_group(group)
    done = {label for label, *_ in results}
    missing = [label for label, _ in cases if label not in done]
    assert r.returncode == 0 and not missing, (
        f"the child ended with {r.returncode} after {len(results)} of {len(cases)} cases; "
        f"the first not done: {missing[:1]}\n{r.stderr[-2000:]}"
    )
    counts = {}
    for _, outcome, *_ in results:
        counts[outcome] = counts.get(outcome, 0) + 1
    slowest = max(results, key=lambda x: x[3], default=None)
    print(f"{group}: {len(results)} cases: {counts}; slowest {slowest[0]!r} {slowest[3]:.1f} s" if slowest else group)
    defects = [x for x in results if x[1] not in ("ok", "refused", "type")]
    assert not defects, "\n".join(f"{o}: {label}: {m}" for label, o, m, _ in defects)


def test_named_defects_are_refused():
    """The Python defects issue 29 names: a transmissibility of an all-zero input
    (NaN before), an unknown stepper input (a bare KeyError listing nothing before),
    absurd dynamics work (hours of work before), each refused with a clear message."""
    import numpy as np

    import seatdyn

    good = np.sin(np.linspace(0.0, 200.0, 4096))
    with pytest.raises(seatdyn.InputError, match="carries no vibration"):
        seatdyn.transmissibility(np.zeros(4096), good, 100.0)
    stepper = seatdyn.Stepper(seatdyn.Model.load(SEAT))
    with pytest.raises(KeyError) as e:
        stepper.set_input("nosuch", 1.0)
    assert isinstance(e.value, seatdyn.UnknownNameError)
    assert str(e.value) == "no input `nosuch` (the model has no inputs)"
    duffing = seatdyn.Model.load(DUFFING)
    with pytest.raises(seatdyn.InputError, match=r"periods = 1000000000.*forcing periods to integrate.*ask for fewer"):
        seatdyn.lyapunov(duffing, periods=10**9)
    with pytest.raises(seatdyn.InputError, match="points = 1000000000"):
        seatdyn.poincare(duffing, "mass", points=10**9)
    with pytest.raises(seatdyn.InputError, match="transient = 1000000000000"):
        seatdyn.bifurcation(duffing, "forcing.amplitude", [0.2, 0.3], "mass", transient=10**12)


def test_no_python_exception_names_a_command_line_flag():
    flagged = []
    for group in sorted(GROUPS):
        _, results, _ = run_group(group)
        flagged += [(label, m) for label, o, m, _ in results if o == "refused" and " --" in f" {m}"]
    assert not flagged, f"{len(flagged)} messages name a flag, e.g. {flagged[:3]}"
