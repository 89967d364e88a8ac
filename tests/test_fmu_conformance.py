"""FMI conformance of the FMU core, for FMI 2.0 and FMI 3.0 alike (parametrised over the
version) and for both kinds of FMU (the pendulum plant and the adaptive pendulum controller):

- the state machine: every API function in every reachable state, from ONE table derived from
  the standards' state-machine tables: allowed -> OK and the state after the call; refused ->
  Error, a logged message naming the function, the state unchanged; never Fatal;
- the communication-point tolerance of doStep, just inside and just outside its boundary;
- an FMU state saved, serialized, deserialized and set into a fresh instance: the lifecycle
  state comes back and the trajectory goes on bit-identical; corrupted, truncated and forged
  buffers are refused;
- the ModelStructure dependencies of modelDescription.xml against what the C computes, in
  Initialization Mode (<InitialUnknowns>) and between steps (<Outputs>).
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable
from ctypes import byref, c_char_p, c_double, c_int, c_uint, c_void_p
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import pytest
from fmu_raw import (
    Raw,
    Raw3,
    deserialize,
    free_state,
    get_state,
    model_description,
    raw,
    serialize,
    serialized_size,
    set_state,
)

from smfc_fmi.build import fmu as fmub

pytestmark = pytest.mark.c

VERSIONS = (2, 3)
KINDS = ("plant", "controller")
#: the FMI 3 controller in float32 (Float32 variables): the state machine and FMU states
F32 = "controller-float32"
WITH_F32 = [(v, k) for v in VERSIONS for k in KINDS] + [(3, F32)]
#: the controller in q16.16 (FMI 2 and 3): the fixed-point C behind the same core
Q16 = "controller-q16.16"
WITH_Q16 = WITH_F32 + [(v, Q16) for v in VERSIONS]
ERROR, FATAL = 3, 4

# -- the state machine, once for both versions -------------------------------------------------
#: The states an instance of these FMUs can be in, one letter each:
#:   I  Instantiated (FMI 2 "instantiated")
#:   N  Initialization Mode
#:   S  stepComplete (FMI 2) / Step Mode (FMI 3)
#:   D  a doStep returned Discard: stepFailed (FMI 2); FMI 3 Step Mode with terminateSimulation
#:      = true, where the importer may only get values, terminate, reset or restore a state
#:   T  Terminated
#: Not reachable: stepInProgress and stepCanceled (FMI 2: doStep is synchronous, never
#: Pending), FMI 3 Configuration, Reconfiguration, Event, Intermediate Update and Clock
#: Activation Mode (no structural parameters, hasEventMode = providesIntermediateUpdate =
#: false, no clocks). Error and Fatal: see PSEUDO_STATES and FATAL.
STATE_NAMES = {"I": "Instantiated", "N": "Initialization Mode", "S": "Step Mode",
               "D": "step discarded", "T": "Terminated"}
ALL = "INSDT"

#: Where each function is allowed: (FMI 2 states, FMI 3 states); None = not a function of that
#: version, "" = refused in every state. Derived from
#:   FMI 2.0.4, section 4.2.4 "State Machine of Calling Sequence from Master to Slave": the
#:   table of functions per state (columns instantiated, initialization mode, stepComplete,
#:   stepFailed, terminated; its numbered conditions 1, 3, 6 for fmi2SetXXX are the Set rows
#:   below, 2 and 8 for fmi2GetXXX the Get row);
#:   FMI 3.0, sections "State Machine and Semantics" (super state FMU State Setable: FMU-state
#:   functions, SetDebugLogging, Reset; states Instantiated, Initialization Mode, super state
#:   Initialized: Terminate; Terminated) and "State Machine for Co-Simulation" (Step Mode:
#:   Get/Set of inputs and tunable parameters, DoStep), and fmi3DoStep's terminateSimulation.
#: A capability the modelDescription.xml declares false (providesDirectionalDerivative,
#: maxOutputDerivativeOrder = 0, hasEventMode, no structural parameters, asynchronous doStep)
#: is refused in every state with a logged reason.
TABLE: dict[str, tuple[str | None, str | None]] = {
    "SetDebugLogging": (ALL, ALL),
    "SetupExperiment": ("I", None),  # FMI 3: part of EnterInitializationMode
    "EnterInitializationMode": ("I", "I"),
    "ExitInitializationMode": ("N", "N"),
    "Terminate": ("SD", "SD"),
    "Reset": (ALL, ALL),
    "Get(output)": ("NSDT", "NSDT"),
    "Set(input)": ("INS", "INS"),  # conditions 1, 3, 6
    "Set(tunable parameter)": ("INS", "INS"),  # conditions 1, 3, 6
    "Set(fixed parameter or exact local)": ("IN", "IN"),  # conditions 1, 3
    "Set(output)": ("", ""),  # calculated: never settable
    "GetFMUstate": (ALL, ALL),
    "SetFMUstate": (ALL, ALL),
    "FreeFMUstate": (ALL, ALL),
    "SerializedFMUstateSize": (ALL, ALL),
    "SerializeFMUstate": (ALL, ALL),
    "DeSerializeFMUstate": (ALL, ALL),
    "GetDirectionalDerivative": ("", ""),
    "DoStep": ("S", "S"),
    "CancelStep": ("", None),  # only in stepInProgress
    "GetStatus": ("", None),  # fmi2DoStepStatus: only after fmi2Pending
    "GetRealStatus(LastSuccessfulTime)": ("SDT", None),
    "GetIntegerStatus": ("", None),  # FMI 2 defines no integer status kind
    "GetBooleanStatus(Terminated)": ("SDT", None),
    "GetStringStatus": ("", None),  # fmi2PendingStatus: only after fmi2Pending
    "EnterEventMode": (None, ""),
    "EnterStepMode": (None, ""),  # only from Event Mode
    "EnterConfigurationMode": (None, ""),
    "GetOutputDerivatives": (None, ""),
}
#: the state after an allowed call (other allowed calls keep the state)
NEXT = {"EnterInitializationMode": "N", "ExitInitializationMode": "S", "Terminate": "T",
        "Reset": "I"}
#: Reached through a path, expected to behave like a state of the table:
#:   R  after Reset from Step Mode: Instantiated again (FMI 2 4.2.4, FMI 3 fmi3Reset);
#:   E  after an Error (a refused doStep) in Step Mode. The standards let the importer call
#:      only FreeInstance, Reset, SetFMUstate, GetXXX (for debugging) and the FMU-state and
#:      logging functions after an Error (FMI 2 2.1.3 fmi2Error, FMI 3 fmi3Error); this FMU
#:      refuses a bad call without changing anything (spec/fmi.md, "Bad inputs and calls"), so
#:      all of those work, as does everything else that Step Mode allows.
PSEUDO_STATES = {"R": "I", "E": "S"}
ERROR_STATE_ALLOWED = ("Reset", "SetFMUstate", "Get(output)", "SetDebugLogging", "GetFMUstate",
                       "FreeFMUstate", "SerializedFMUstateSize", "SerializeFMUstate",
                       "DeSerializeFMUstate")


def allowed(version: int, op: str, state: str) -> bool:
    states = TABLE[op][0 if version == 2 else 1]
    assert states is not None
    return PSEUDO_STATES.get(state, state) in states


def ops(version: int) -> list[str]:
    return [op for op, v in TABLE.items() if v[0 if version == 2 else 1] is not None]


@pytest.mark.unit
def test_table_is_consistent() -> None:
    """The table's own invariants: only known states, each version's transitions allowed where
    they start, and the error state's functions allowed after an Error."""
    for op, per_version in TABLE.items():
        for states in per_version:
            assert states is None or set(states) <= set(ALL), op
    for v in VERSIONS:
        assert all(allowed(v, op, "E") for op in ERROR_STATE_ALLOWED)
        assert [allowed(v, "DoStep", s) for s in ALL] == [False, False, True, False, False]
        assert [allowed(v, "Terminate", s) for s in ALL] == [False, False, True, True, False]


# -- the FMUs -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Roles:
    """The variables a table row uses, and how to reach the states of one FMU."""

    output: str  # an output that stays finite when a step is discarded
    input: str
    fixed: str  # a fixed parameter or an initial="exact" local: settable before init only
    tunable: str | None
    start: dict[str, float]  # start values of every run (Instantiated)
    discard_start: dict[str, float]  # start values that make the first doStep discard
    discard_input: dict[str, float]
    h_discard: float


ROLES = {
    "plant": Roles("theta", "u", "m", None, {}, {}, {"u": 1e308}, 1.0),
    "controller": Roles("s", "theta", "K_hat", "lam",
                        {"theta": 0.3, "dtheta": -0.5, "theta_d": 0.1, "dtheta_d": 0.2,
                         "ddtheta_d": 0.05, "K_hat": 1.0},  # K_hat > 0: u sees sign(s)
                        {"g_hat": 1e308, "m_hat": 1e6}, {"theta": 1.5}, 1e-3),
}


@dataclass
class Fmu:
    path: Path
    unzipdir: str
    roles: Roles


@pytest.fixture(scope="module")
def built(pendulum_plans: dict, tmp_path_factory: pytest.TempPathFactory) -> dict:
    """(kind, version) -> the cached FMU (float64), extracted once."""
    from fmpy import extract

    base = tmp_path_factory.mktemp("conformance")
    out = {}
    for v in VERSIONS:
        for kind in KINDS:
            path = (fmub.plant_fmu("pendulum", v) if kind == "plant" else
                    fmub.controller_fmu(pendulum_plans["adaptive_gain"], "float64", v))
            out[(kind, v)] = Fmu(path, extract(str(path), str(base / f"{kind}{v}")),
                                 ROLES[kind])
    path = fmub.controller_fmu(pendulum_plans["adaptive_gain"], "float32", 3)
    out[(F32, 3)] = Fmu(path, extract(str(path), str(base / "f32")),
                        replace(ROLES["controller"], discard_start={"g_hat": 3e38, "m_hat": 1e6}))
    for v in VERSIONS:  # never discards (a saturated output is finite): no state D
        path = fmub.controller_fmu(pendulum_plans["adaptive_gain"], "q16.16", v)
        out[(Q16, v)] = Fmu(path, extract(str(path), str(base / f"q16_{v}")),
                            ROLES["controller"])
    return out


@pytest.fixture(scope="module")
def instances(built: dict) -> Any:
    """(kind, version) -> one Raw / Raw3 per module (its binary and prototypes loaded once;
    `renew()` gives a fresh instance)."""
    made = {key: raw(key[1], f.path, f.unzipdir) for key, f in built.items()}
    yield made
    for r in made.values():
        r.free()


def reach(r: Raw | Raw3, roles: Roles, state: str) -> None:
    """Drive a fresh instance into `state` (a letter of ALL or PSEUDO_STATES)."""
    r.renew()
    start = {**roles.start, **(roles.discard_start if state == "D" else {})}
    if start:
        assert r.set(start) == 0
    if state == "I":
        return
    assert r.enter() == 0
    if state == "N":
        return
    assert r.exit() == 0
    if state == "D":
        assert r.set(roles.discard_input) == 0
        assert r.step(0.0, roles.h_discard) == 2
    elif state == "T":
        assert r.terminate() == 0
    elif state == "E":
        assert r.step(0.5, 1e-3) == ERROR  # not the FMU's communication point
    elif state == "R":
        assert r.step(0.0, 1e-3) == 0
        assert _fn(r, "Reset")(r.c) == 0
    r.messages.clear()


def state_of(r: Raw | Raw3, roles: Roles) -> str:
    """The state an instance is in, from calls whose acceptance tells the states apart (may
    change the instance: call last)."""
    if r.get([roles.output])[0] == ERROR:
        return "I"
    if r.set({roles.fixed: 0.5}) == 0:
        return "N"
    if r.set({roles.input: 0.1}) == 0:
        return "S"
    return "D" if r.terminate() == 0 else "T"


def _fn(r: Raw | Raw3, name: str) -> Any:
    return getattr(r.dll, f"fmi{r.version}{name}")


def _with_state(r: Raw | Raw3, then: Callable[[c_void_p], int]) -> int:
    status, st = get_state(r)
    assert status == 0
    return then(st)


def _serialized(r: Raw | Raw3) -> bytes:
    status, st = get_state(r)
    assert status == 0
    status, blob = serialize(r, st)
    assert status == 0
    return blob


def call(r: Raw | Raw3, roles: Roles, op: str) -> tuple[int, str]:
    """Call the function of a table row: (status, the C function's name)."""
    v = r.version
    three = v == 3
    typ = r.types[roles.output] if isinstance(r, Raw3) else "Real"
    get_name, set_name = f"fmi{v}Get{typ}", f"fmi{v}Set{typ}"
    if op.startswith("Get(output)"):
        return r.get([roles.output])[0], get_name
    if op.startswith("Set("):
        name = {"Set(input)": roles.input, "Set(tunable parameter)": roles.tunable,
                "Set(fixed parameter or exact local)": roles.fixed,
                "Set(output)": roles.output}[op]
        assert name is not None
        return r.set({name: 0.5}), set_name
    if "FMUstate" in op:
        name = op.replace("FMUstate", "FMUState").replace("DeSerialize", "Deserialize") \
            if three else op
        return {
            "GetFMUstate": lambda: get_state(r)[0],
            "SetFMUstate": lambda: _with_state(r, lambda st: set_state(r, st)),
            "FreeFMUstate": lambda: _with_state(r, lambda st: free_state(r, st)),
            "SerializedFMUstateSize": lambda: _with_state(r, lambda st: serialized_size(r, st)[0]),
            "SerializeFMUstate": lambda: _with_state(r, lambda st: serialize(r, st)[0]),
            "DeSerializeFMUstate": lambda: deserialize(r, _serialized(r))[0],
        }[op](), f"fmi{v}{name}"
    i, d, s = c_int(), c_double(), c_char_p()
    vr, order, value = (c_uint * 1)(r.vr[roles.output]), (c_int * 1)(1), (c_double * 1)()
    calls: dict[str, Callable[[], int]] = {
        "SetDebugLogging": lambda: _fn(r, "SetDebugLogging")(r.c, 1, 0, None),
        "SetupExperiment": lambda: _fn(r, "SetupExperiment")(r.c, 0, 0.0, 0.0, 0, 0.0),
        "EnterInitializationMode": r.enter if three else
        (lambda: _fn(r, "EnterInitializationMode")(r.c)),
        "ExitInitializationMode": r.exit,
        "Terminate": r.terminate,
        "Reset": lambda: _fn(r, "Reset")(r.c),
        "DoStep": lambda: r.step(0.0, 1e-3),
        "CancelStep": lambda: _fn(r, "CancelStep")(r.c),
        "GetStatus": lambda: _fn(r, "GetStatus")(r.c, 0, byref(i)),
        "GetRealStatus(LastSuccessfulTime)": lambda: _fn(r, "GetRealStatus")(r.c, 2, byref(d)),
        "GetIntegerStatus": lambda: _fn(r, "GetIntegerStatus")(r.c, 0, byref(i)),
        "GetBooleanStatus(Terminated)": lambda: _fn(r, "GetBooleanStatus")(r.c, 3, byref(i)),
        "GetStringStatus": lambda: _fn(r, "GetStringStatus")(r.c, 1, byref(s)),
        "EnterEventMode": lambda: _fn(r, "EnterEventMode")(r.c),
        "EnterStepMode": lambda: _fn(r, "EnterStepMode")(r.c),
        "EnterConfigurationMode": lambda: _fn(r, "EnterConfigurationMode")(r.c),
        "GetOutputDerivatives": lambda: _fn(r, "GetOutputDerivatives")(r.c, vr, 1, order,
                                                                      value, 1),
        "GetDirectionalDerivative": (
            (lambda: _fn(r, "GetDirectionalDerivative")(r.c, vr, 1, vr, 1, value, 1, value, 1))
            if three else
            (lambda: _fn(r, "GetDirectionalDerivative")(r.c, vr, 1, vr, 1, value, value))),
    }
    name = op.split("(")[0]
    return calls[op](), f"fmi{v}{name}"


@pytest.mark.parametrize("version,kind,state", [
    (v, k, s) for v, k in WITH_Q16 for s in (*ALL, *PSEUDO_STATES) if (k, s) != (Q16, "D")])
def test_state_machine(version: int, kind: str, state: str, built: dict, instances: dict) -> None:
    """Every function of the table in `state`, each on a fresh instance: allowed -> OK, no
    error logged, the state after as the table says; refused -> Error with a logged message
    naming the function (and the state when the function exists in other states), unchanged."""
    r, roles = instances[(kind, version)], built[(kind, version)].roles
    as_state = PSEUDO_STATES.get(state, state)
    wrong = []
    for op in ops(version):
        if op == "Set(tunable parameter)" and roles.tunable is None:
            continue
        reach(r, roles, state)
        status, fn = call(r, roles, op)
        errors = [m for s, _, m in r.messages if s == ERROR]
        ok = allowed(version, op, state)
        want_next = NEXT.get(op, as_state) if ok else as_state
        got_next = state_of(r, roles)
        problem = None
        if status == FATAL:
            problem = "Fatal"
        elif ok and (status != 0 or errors):
            problem = f"refused ({status}, {errors})"
        elif not ok and status != ERROR:
            problem = f"accepted with status {status}"
        elif not ok and not any(fn in m for m in errors):
            problem = f"refused without a logged message naming {fn}: {errors}"
        elif got_next != want_next:
            problem = f"state after the call {got_next}, not {want_next}"
        if problem:
            wrong.append(f"{op} in {state}: {problem}")
    assert wrong == []


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("version", VERSIONS)
def test_refusals_name_the_state(version: int, kind: str, built: dict, instances: dict) -> None:
    """A call in the wrong state is logged as '<function>: not allowed in state <state>'."""
    r, roles = instances[(kind, version)], built[(kind, version)].roles
    for state in ALL:
        for op in ("Terminate", "DoStep", "ExitInitializationMode", "Get(output)"):
            if allowed(version, op, state):
                continue
            reach(r, roles, state)
            status, fn = call(r, roles, op)
            assert status == ERROR
            assert [m for s, _, m in r.messages if s == ERROR] == \
                [f"{fn}: not allowed in state {STATE_NAMES[state]}"], (op, state)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("version", VERSIONS)
def test_free_instance_in_every_state(version: int, kind: str, built: dict,
                                      instances: dict) -> None:
    """FreeInstance is allowed in every state (with NULL: ignored) and logs nothing."""
    r, roles = instances[(kind, version)], built[(kind, version)].roles
    for state in [*ALL, *PSEUDO_STATES]:
        reach(r, roles, state)
        assert get_state(r)[0] == 0  # a live FMU state is freed with the instance
        doomed, r.c = r.c, None
        _fn(r, "FreeInstance")(doomed)
        assert r.messages == []
        r.renew()  # FreeInstance(NULL) first: ignored


@pytest.mark.parametrize("version", VERSIONS)
def test_instantiate_refuses_missing_names(version: int, built: dict, instances: dict) -> None:
    """Instantiate with a NULL or empty instance name returns NULL after logging why."""
    r = instances[("plant", version)]
    r.renew()  # (FMI 2: makes this instance's logger the one fmpy's proxy serves)
    for name in (None, b""):
        r.messages.clear()
        if version == 2:
            inst = r.dll.fmi2Instantiate(name, 1, r.guid, None, byref(r.cb), 0, 1)
        else:
            from fmu_raw import NO_UPDATE

            inst = r.dll.fmi3InstantiateCoSimulation(name, r.token.encode(), None, False, True,
                                                     False, False, None, 0, None, r.cb,
                                                     NO_UPDATE)
        assert inst is None
        assert [(s, m.split(": ", 1)[1]) for s, _, m in r.messages] == \
            [(ERROR, "missing instance name")]


@pytest.mark.parametrize("version", VERSIONS)
def test_debug_logging_categories(version: int, built: dict, instances: dict) -> None:
    """SetDebugLogging: logAll enables every category, a single category only itself, off
    (nCategories = 0) all of them; errors are logged whatever the setting."""
    r = instances[("controller", version)]
    r.renew(logging_on=False)
    assert r.set({"lam": -1.0}) == ERROR  # below its minimum: an error, always logged
    assert len(r.messages) == 1
    fn = _fn(r, "SetDebugLogging")

    def logged_after(categories: list[bytes], on: int = 1) -> set[str]:
        cats = (c_char_p * max(len(categories), 1))(*categories)
        assert fn(r.c, 0, 0, None) == 0  # everything off first
        assert fn(r.c, on, len(categories), cats if categories else None) == 0
        r.messages.clear()
        assert r.set({"theta": 4.0}) == 1  # clamped to pi: a warning
        assert _fn(r, "Reset")(r.c) == 0  # an event
        return {c for _, c, _ in r.messages}

    both = {"logEvents", "logStatusWarning"}
    assert logged_after([]) == both  # on, no categories: everything
    assert logged_after([], on=0) == set()
    assert logged_after([b"logAll"]) == both
    assert logged_after([b"logAll"], on=0) == set()
    assert logged_after([b"logStatusWarning"]) == {"logStatusWarning"}
    assert logged_after([b"logEvents"]) == {"logEvents"}
    assert fn(r.c, 1, 1, (c_char_p * 1)(b"logNonsense")) == ERROR


#: the longest resource path the core parses (its buffer of 1024 bytes holds the path, a
#: trailing '/' and the NUL)
MAX_RESOURCE_PATH = 1022


@pytest.mark.parametrize("version", VERSIONS)
def test_resource_path_length_limit(version: int, built: dict, instances: dict) -> None:
    """A resource path of MAX_RESOURCE_PATH characters is parsed and logged (the log line is
    truncated), one character more is logged as not usable; both instances work."""
    from fmu_raw import NO_UPDATE

    r = instances[("plant", version)]
    r.renew()
    for n, usable in ((MAX_RESOURCE_PATH, True), (MAX_RESOURCE_PATH + 1, False)):
        path = "/" + "r" * (n - 1)
        location = ("file://" + path if version == 2 else path).encode()
        r.messages.clear()
        if version == 2:
            inst = r.dll.fmi2Instantiate(b"res", 1, r.guid, location, byref(r.cb), 0, 1)
        else:
            inst = r.dll.fmi3InstantiateCoSimulation(b"res", r.token.encode(), location, False,
                                                     True, False, False, None, 0, None, r.cb,
                                                     NO_UPDATE)
        assert inst is not None
        _fn(r, "FreeInstance")(inst)
        msgs = [m for _, _, m in r.messages]
        assert any(m.startswith("resources: /rrr") for m in msgs) == usable, n  # (truncated)
        assert any("is not usable; ignored" in m for m in msgs) == (not usable), n


# -- the communication-point tolerance ----------------------------------------------------------
def doc_tolerance(t: float) -> float:
    """The documented tolerance of doStep's communication-point check (spec/fmi.md)."""
    return 1e-9 * max(1.0, abs(t))


@pytest.mark.parametrize("t0", [0.0, 0.5, 1000.0, -2000.0])
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("version", VERSIONS)
def test_communication_point_tolerance(version: int, kind: str, t0: float, built: dict,
                                       instances: dict) -> None:
    """doStep(t) with |t - time| at 1.01 x the tolerance is refused (the instance unchanged),
    at 0.99 x accepted, on both sides, at |t| below and above 1 (a 1000x looser tolerance
    fails here, so does one that does not scale with |t|)."""
    r, roles = instances[(kind, version)], built[(kind, version)].roles
    r.renew()
    r.init(roles.start, t0)
    h = 1e-3
    now = t0
    for side in (1.0, -1.0):
        tol = doc_tolerance(now)
        for out in (1.01 * tol, -1.01 * tol):
            assert r.step(now + out, h) == ERROR, (now, out)
        assert any("does not match the FMU time" in m for _, _, m in r.messages)
        inside = now + side * 0.99 * tol
        assert inside != now
        assert r.step(inside, h) == 0, (now, side)
        now = inside + h  # the master's grid: the FMU time is t + h
    assert r.step(now, h) == 0


@pytest.mark.parametrize("t_stop", [0.25, 1500.0])
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("version", VERSIONS)
def test_stop_time(version: int, kind: str, t_stop: float, built: dict,
                   instances: dict) -> None:
    """With stopTime defined, a doStep ending past it by more than the tolerance is refused
    (FMI 2 fmi2SetupExperiment, FMI 3 fmi3EnterInitializationMode: "the FMU has to return
    Error"); ending within the tolerance is accepted; without stopTime any end is accepted."""
    r, roles = instances[(kind, version)], built[(kind, version)].roles
    t0 = t_stop - 0.01
    for defined in (True, False):
        r.renew()
        if roles.start:
            assert r.set(roles.start) == 0
        status = (r.dll.fmi2SetupExperiment(r.c, 0, 0.0, t0, defined, t_stop)
                  or r.dll.fmi2EnterInitializationMode(r.c)) if version == 2 else \
            r.dll.fmi3EnterInitializationMode(r.c, False, 0.0, t0, defined, t_stop)
        assert status == 0 and r.exit() == 0
        tol = doc_tolerance(t_stop)
        beyond = r.step(t0, t_stop + 1.01 * tol - t0)
        assert beyond == (ERROR if defined else 0)
        if defined:
            assert any("past stopTime" in m for _, _, m in r.messages)
            assert r.step(t0, t_stop + 0.99 * tol - t0) == 0


# -- FMU states restored into a fresh instance --------------------------------------------------
def _inputs(kind: str, k: int) -> dict[str, float]:
    """Time-varying inputs (inside every declared range)."""
    if kind == "plant":
        return {"u": math.sin(0.37 * k)}
    start = {n: x for n, x in ROLES["controller"].start.items() if n != "K_hat"}
    return {**start, "theta": 0.3 * math.cos(0.05 * k),
            "dtheta": -0.5 + 0.01 * k}


def _outputs(r: Raw | Raw3) -> list[float]:
    md = model_description(str(r.path))
    status, values = r.get([v.name for v in md.modelVariables if v.causality == "output"])
    assert status == 0
    return values


def _run(r: Raw | Raw3, kind: str, ks: range, h: float) -> list[list[float]]:
    out = []
    for k in ks:
        assert r.set(_inputs(kind, k)) == 0
        out.append(_outputs(r))
        assert r.step(k * h, h) == 0
    out.append(_outputs(r))
    return out


@pytest.mark.parametrize("version,kind", WITH_Q16)
def test_restore_serialized_state_into_fresh_instance(version: int, kind: str, built: dict,
                                                      instances: dict) -> None:
    """Run N steps, save, serialize, free the instance; a fresh one (Instantiated, never
    initialized) deserializes and sets the state and steps on in Step Mode: the trajectory is
    bit-identical to an uninterrupted run (what fmusim does before initialisation)."""
    f = built[(kind, version)]
    r = instances[(kind, version)]
    h, n, m = 1e-3, 30, 30
    r.renew()
    r.init(f.roles.start)
    whole = _run(r, kind, range(n + m), h)

    r.renew()
    r.init(f.roles.start)
    _run(r, kind, range(n), h)
    blob = _serialized(r)
    r.renew()  # the first instance is gone
    assert r.get([f.roles.output])[0] == ERROR  # a fresh instance: Instantiated
    r.messages.clear()
    status, st = deserialize(r, blob)
    assert status == 0 and set_state(r, st) == 0
    assert r.messages == []
    resumed = _run(r, kind, range(n, n + m), h)
    assert resumed == whole[n:]  # bit-identical
    assert r.set({f.roles.fixed: 0.5}) == ERROR  # Step Mode: not settable any more

    # a state saved in Instantiated takes a stepping instance back to Instantiated
    r.renew()
    status, early = get_state(r)
    assert r.enter() == 0 and r.exit() == 0 and r.step(0.0, h) == 0
    assert set_state(r, early) == 0
    assert r.get([f.roles.output])[0] == ERROR and r.enter() == 0


#: the serialized layout (c_runtime/fmu/smfc_fmu_core.c): header magic, token hash, payload
#: size, checksum (u64 each), then the lifecycle state (u64), the dynamic part (time, t_start,
#: last successful time: doubles; terminated, dirty: ints; t_stop: double, stop_defined: int,
#: padding) and the model data
HEADER, LIFECYCLE, DYNAMIC = 32, 8, 48
ST_STEP = 1 << 2


def fnv1a(data: bytes) -> int:
    h = 1469598103934665603
    for b in data:
        h = ((h ^ b) * 1099511628211) & (2**64 - 1)
    return h


def forged(blob: bytes, offset: int, fmt: str, value: Any) -> bytes:
    """`blob` with one payload field replaced and a valid checksum."""
    b = bytearray(blob)
    struct.pack_into("<" + fmt, b, offset, value)
    struct.pack_into("<Q", b, 24, fnv1a(bytes(b[HEADER:])))
    return bytes(b)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("version", VERSIONS)
def test_bad_serialized_states_refused(version: int, kind: str, built: dict,
                                       instances: dict) -> None:
    """Every truncation, extension and single-byte change of a serialized state is refused
    with Error and a logged reason, and so is a forged one with a valid checksum but an
    impossible lifecycle state or an out-of-range value; the instance stays usable."""
    f = built[(kind, version)]
    r = instances[(kind, version)]
    r.renew()
    r.init(f.roles.start)
    assert r.step(0.0, 1e-3) == 0
    blob = _serialized(r)
    size = len(blob)
    assert struct.unpack_from("<Q", blob, HEADER)[0] == ST_STEP
    r.renew()
    bad = [blob[:n] for n in range(size)] + [blob + b"\0"]
    bad += [blob[:i] + bytes([blob[i] ^ x]) + blob[i + 1:] for i in range(size)
            for x in (0x01, 0x80)]
    for lifecycle in (0, 3, 1 << 5, 1 << 40):
        bad.append(forged(blob, HEADER, "Q", lifecycle))
    bad.append(forged(blob, HEADER + LIFECYCLE + 24, "i", 2))  # terminated is 0 or 1
    bad.append(forged(blob, HEADER + LIFECYCLE, "d", math.nan))  # time
    bad.append(forged(blob, HEADER + LIFECYCLE + 40, "i", 7))  # stop_defined is 0 or 1
    if kind == "plant":  # model data: m, l, g, theta0, dtheta0, dt_max (doubles) ...
        model = HEADER + LIFECYCLE + DYNAMIC
        bad.append(forged(blob, model, "d", -1.0))  # m < min
        bad.append(forged(blob, model + 40, "d", 0.0))  # dt_max < min
    for i, b in enumerate(bad):
        r.messages.clear()
        status, _ = deserialize(r, b)
        assert status == ERROR, i
        assert any(s == ERROR and "Deserialize" in m.replace("DeSerialize", "Deserialize")
                   for s, _, m in r.messages), (i, r.messages)
    assert deserialize(r, forged(blob, HEADER, "Q", ST_STEP))[0] == 0  # the forger is right
    status, st = deserialize(r, blob)
    assert status == 0 and set_state(r, st) == 0 and r.step(1e-3, 1e-3) == 0


# -- ModelStructure dependencies against the C -------------------------------------------------
def _declared(unknowns: list[Any]) -> dict[str, set[str]]:
    out = {}
    for u in unknowns:
        assert u.dependencies is not None, u.variable.name  # never "depends on everything"
        assert u.dependenciesKind == ["dependent"] * len(u.dependencies)
        out[u.variable.name] = {d.name for d in u.dependencies}
    return out


def _changed(r: Raw | Raw3, outputs: list[str], name: str, value: float) -> set[str]:
    base = r.get(outputs)
    assert base[0] == 0
    assert r.set({name: value}) == 0
    after = r.get(outputs)
    assert after[0] == 0
    return {o for o, a, b in zip(outputs, base[1], after[1]) if a != b}


def _perturbations(v: Any) -> list[float]:
    x0 = float(v.start)
    lo = -math.inf if v.min is None else float(v.min)
    hi = math.inf if v.max is None else float(v.max)
    return [min(max(x, lo), hi) for x in (x0 + 0.25, x0 - 0.5, 1.7 * x0 + 0.05)]


@pytest.mark.parametrize("kind", [*KINDS, Q16])
@pytest.mark.parametrize("version", VERSIONS)
def test_dependencies_match_the_c(version: int, kind: str, built: dict, instances: dict) -> None:
    """<InitialUnknowns> and <Outputs> declare dependencies (with dependenciesKind) for every
    output, and changing a known changes exactly the outputs declared dependent on it: in
    Initialization Mode every input and initial="exact" variable, in Step Mode every input."""
    from fmpy.validation import validate_fmu

    f = built[(kind, version)]
    assert validate_fmu(str(f.path)) == []
    md = model_description(str(f.path))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    init_deps, step_deps = _declared(md.initialUnknowns), _declared(md.outputs)
    assert set(init_deps) == set(step_deps) == set(outputs)
    knowns = [v for v in md.modelVariables if v.causality == "input" or v.initial == "exact"]
    r = instances[(kind, version)]
    for mode, deps, candidates in (("init", init_deps, knowns),
                                   ("step", step_deps, [v for v in knowns
                                                        if v.causality == "input"])):
        for v in candidates:
            want = {o for o in outputs if v.name in deps[o]}
            seen: set[str] = set()
            for value in _perturbations(v):
                r.renew()
                if f.roles.start:
                    assert r.set(f.roles.start) == 0
                assert r.enter() == 0
                if mode == "step":
                    assert r.exit() == 0
                changed = _changed(r, outputs, v.name, value)
                assert changed <= want, (mode, v.name, changed, want)  # nothing undeclared
                seen |= changed
            # nothing declared in vain (flags: declared on every known, set by few values)
            assert seen == want - {fmub.FLAGS_OUTPUT}, (mode, v.name, seen, want)


# -- edges of the core: printable text, resource URIs, clamping, FMU-state limits ---------------
def _instantiate(r: Raw | Raw3, token: bytes, location: bytes | None) -> Any:
    from fmu_raw import NO_UPDATE

    if isinstance(r, Raw):
        return r.dll.fmi2Instantiate(b"x", 1, token, location, byref(r.cb), 0, 1)
    return r.dll.fmi3InstantiateCoSimulation(b"x", token, location, False, True, False, False,
                                             None, 0, None, r.cb, NO_UPDATE)


@pytest.mark.parametrize("version", VERSIONS)
def test_untrusted_text_is_logged_printable_and_truncated(version: int, instances: dict) -> None:
    """A wrong token is logged with control characters as '?' and cut to 116 characters
    followed by '...'."""
    r = instances[("plant", version)]
    r.renew()
    r.messages.clear()
    assert _instantiate(r, b"\x01\x7f" + b"g" * 300, None) is None
    shown = "??" + "g" * 114 + "..."
    assert any(f" {shown} does not match the FMU's " in m for _, _, m in r.messages), r.messages


@pytest.mark.parametrize("location,path", [
    ("file:///tmp/%7e%7E%41%61/", "/tmp/~~Aa/"),
    ("FILE:///up", "/up/"),
    ("file:///q/a?x=1#f", "/q/a/"),
    ("file://localhost/l/", "/l/"),
    ("C:\\res", "C:\\res/"),
    ("rel/dir/", "rel/dir/"),
    ("file:///nul%00", None), ("file:///cut%4", None), ("file:///hex%g1", None),
    ("ab:/x", None), ("file:relative", None), ("file://host/share", None),
    ("/tab\there", None), ("file:///?only", "/"), ("", None),
])
@pytest.mark.parametrize("version", VERSIONS)
def test_resource_locations(version: int, location: str, path: str | None,
                            instances: dict) -> None:
    """file: URIs (any case of scheme and escapes, authority empty or localhost, query and
    fragment dropped) and native paths are parsed; malformed escapes, encoded NULs, other
    schemes or hosts, relative URIs and control characters are logged as not usable."""
    r = instances[("plant", version)]
    r.renew()
    r.messages.clear()
    token = r.guid if isinstance(r, Raw) else r.token.encode()
    inst = _instantiate(r, token, location.encode())
    assert inst is not None
    _fn(r, "FreeInstance")(inst)
    msgs = [m for _, _, m in r.messages]
    if path is None:
        assert any("is not usable; ignored" in m for m in msgs), msgs
    else:
        assert f"resources: {path} (not used by this FMU)" in msgs, msgs


@pytest.mark.parametrize("version", VERSIONS)
def test_inputs_clamped_on_both_sides(version: int, instances: dict) -> None:
    """An input below its minimum is clamped to the minimum, above its maximum to the
    maximum, with a Warning each; the other values of the call apply."""
    r = instances[("controller", version)]
    r.renew()
    r.init(ROLES["controller"].start)
    assert r.set({"dtheta": -80.0, "theta_d": 0.25}) == 1
    assert r.get(["dtheta", "theta_d"]) == (0, [-50.0, 0.25])
    assert r.set({"dtheta": 80.0}) == 1
    assert r.get(["dtheta"]) == (0, [50.0])
    assert r.set({"dtheta": 50.0}) == 0  # the bound itself: no warning
    assert sum(s == 1 for s, _, _ in r.messages) == 2


MAX_FMU_STATES = 4096  # live FMU states per instance


@pytest.mark.parametrize("version", VERSIONS)
def test_fmu_state_limits_and_handles(version: int, instances: dict) -> None:
    """At most MAX_FMU_STATES live states; a handle passed back to GetFMUState is updated in
    place; NULL and foreign handles, short buffers, a NULL size and another FMU's data are
    refused; freeing NULL is a no-op."""
    from ctypes import c_size_t

    r = instances[("plant", version)]
    other = instances[("controller", version)]
    r.renew()
    r.init()
    states = []
    for _ in range(MAX_FMU_STATES):
        status, st = get_state(r)
        assert status == 0
        states.append(st)
    assert get_state(r)[0] == ERROR
    assert any(f"more than {MAX_FMU_STATES} FMU states" in m for _, _, m in r.messages)
    assert free_state(r, states.pop()) == 0
    reused = c_void_p(states[0].value)
    assert r.step(0.0, 1e-3) == 0
    assert _fn(r, "GetFMUState" if version == 3 else "GetFMUstate")(r.c, byref(reused)) == 0
    assert reused.value == states[0].value  # updated in place
    assert free_state(r, c_void_p()) == 0  # NULL: nothing to free
    stale = states[1].value
    for st in states:
        assert free_state(r, st) == 0 and st.value is None  # FreeFMUState clears the handle
    assert free_state(r, c_void_p(stale)) == ERROR  # freed already
    assert set_state(r, c_void_p(stale)) == ERROR
    status, st = get_state(r)
    assert set_state(r, c_void_p()) == ERROR
    size_fn = _fn(r, "SerializedFMUStateSize" if version == 3 else "SerializedFMUstateSize")
    assert size_fn(r.c, st, None) == ERROR
    n = c_size_t()
    assert size_fn(r.c, st, byref(n)) == 0
    ser = _fn(r, "SerializeFMUState" if version == 3 else "SerializeFMUstate")
    from ctypes import c_char, c_ubyte

    buf = ((c_char if version == 2 else c_ubyte) * (n.value + 8))()
    assert ser(r.c, st, buf, n.value - 1) == ERROR
    assert ser(r.c, st, buf, n.value + 8) == 0  # a larger buffer is fine
    other.renew()
    other.messages.clear()
    assert deserialize(other, _serialized(r))[0] == ERROR  # another FMU's state
    assert any("not a state of this FMU" in m or "expected" in m for _, _, m in other.messages)


@pytest.mark.parametrize("version", VERSIONS)
def test_null_pointers_refused(version: int, instances: dict) -> None:
    """NULL out-arguments and a NULL instance are refused with Error (never dereferenced);
    FreeFMUState(NULL) is a no-op."""
    from ctypes import POINTER, c_char, c_ubyte

    r = instances[("plant", version)]
    r.renew()
    r.init()
    state = "FMUState" if version == 3 else "FMUstate"
    assert _fn(r, f"Get{state}")(r.c, None) == ERROR
    assert any("FMUState is NULL" in m for _, _, m in r.messages)
    assert _fn(r, f"Free{state}")(r.c, None) == 0
    blob = _serialized(r)
    byte = c_char if version == 2 else c_ubyte
    buf = (byte * len(blob)).from_buffer_copy(blob)
    des = _fn(r, "DeserializeFMUState" if version == 3 else "DeSerializeFMUstate")
    assert des(r.c, buf, len(blob), None) == ERROR
    assert des(r.c, POINTER(byte)(), len(blob), byref(c_void_p())) == ERROR
    vr, values = (c_uint * 1)(r.vr["theta"]), (c_double * 2)()
    if version == 3:  # the shape check runs before the core refuses the NULL instance
        assert r.dll.fmi3GetFloat64(None, vr, 1, values, 2) == ERROR
        assert r.dll.fmi3SetFloat64(None, vr, 1, values, 2) == ERROR
        assert r.dll.fmi3GetFloat64(None, vr, 1, None, 1) == ERROR
        assert r.dll.fmi3DoStep(None, 0.0, 1e-3, True, None, None, None, None) == ERROR
        from ctypes import c_bool

        flag, last = c_bool(), c_double()
        for k in range(4):  # each of the four out-arguments NULL in turn
            args = [byref(flag), byref(flag), byref(flag), byref(last)]
            args[k] = None
            assert r.dll.fmi3DoStep(r.c, 0.0, 1e-3, True, *args) == ERROR
        assert sum("an output argument is NULL" in m for _, _, m in r.messages) == 4
    else:
        assert r.dll.fmi2GetReal(None, vr, 1, values) == ERROR
        assert r.dll.fmi2DoStep(None, 0.0, 1e-3, 1) == ERROR
    assert r.step(0.0, 1e-3) == 0  # the instance is unharmed


@pytest.mark.parametrize("version", VERSIONS)
def test_refused_get_writes_nothing_and_logs_once(version: int, instances: dict) -> None:
    """A get naming an unknown value reference is refused before any value is written (no
    partial results), with one message naming it; FMI 3: a NULL values array is refused with
    exactly one message (the shape check's, not a second one from the core)."""
    r = instances[("plant", version)]
    r.renew()
    r.init()
    get = r.dll.fmi2GetReal if version == 2 else r.dll.fmi3GetFloat64
    fn = "fmi2GetReal" if version == 2 else "fmi3GetFloat64"
    vr, values = (c_uint * 2)(r.vr["theta"], 99999), (c_double * 2)(-7.0, -7.0)
    r.messages.clear()
    assert get(r.c, vr, 2, values, *([2] if version == 3 else [])) == ERROR
    assert list(values) == [-7.0, -7.0]
    assert [m for _, _, m in r.messages] == [f"{fn}: unknown value reference 99999"]
    if version == 3:
        r.messages.clear()
        assert get(r.c, vr, 1, None, 1) == ERROR
        assert [m for _, _, m in r.messages] == ["fmi3GetFloat64: values is NULL"]
    assert r.step(0.0, 1e-3) == 0  # the instance is unharmed


# -- the controller's sampling convention at its tolerance -----------------------------------
SAMPLE_TIME = 1e-3  # the pendulum controllers'


def sample_tolerance(t: float) -> float:
    """When t counts as the sample instant t0 + kT (templates/fmu/fmu_controller_model.c.j2)."""
    return 1e-6 * SAMPLE_TIME + 8.0 * 2.220446049250313e-16 * abs(t)


@pytest.mark.parametrize("version", VERSIONS)
def test_sample_instants_at_their_tolerance(version: int, instances: dict) -> None:
    """Within the sample tolerance of t0 + kT the controller treats t as the sample instant:
    a get computes u_k on demand from the inputs now (outside it the outputs are held), and a
    doStep ending there does not execute sample k (ending beyond it does: K_hat moves)."""
    r = instances[("controller", version)]
    start = ROLES["controller"].start
    a = {"theta": 0.3, "dtheta": -0.5}
    b = {"theta": -0.2, "dtheta": 0.4}
    outs = ["u", "s"]
    r.renew()
    r.init(start)
    assert r.set(a) == 0
    u_a = r.get(outs)
    assert r.step(0.0, SAMPLE_TIME / 2) == 0
    assert r.set(b) == 0
    assert r.get(outs) == u_a  # held between the sample instants
    status, half = get_state(r)
    tol = sample_tolerance(SAMPLE_TIME)

    def branch(end: float) -> tuple[tuple[int, list[float]], list[float]]:
        assert set_state(r, half) == 0
        assert r.step(SAMPLE_TIME / 2, end - SAMPLE_TIME / 2) == 0
        return r.get(outs), r.get(["K_hat"])[1]

    on_time, k_one = branch(SAMPLE_TIME)
    assert on_time != u_a  # u_1 from the inputs b
    assert branch(SAMPLE_TIME - 0.5 * tol) == (on_time, k_one)  # inside: the sample instant
    assert branch(SAMPLE_TIME - 1.5 * tol)[0] == u_a  # outside: still held
    k_before = branch(SAMPLE_TIME + 0.5 * tol)[1]
    assert k_before == k_one  # sample 1 not executed yet
    assert branch(SAMPLE_TIME + 1.5 * tol)[1] != k_one  # executed: x_2


@pytest.mark.parametrize("version", VERSIONS)
def test_experiment_setup_checked(version: int, instances: dict) -> None:
    """startTime must be finite and a defined stopTime >= startTime (equal is allowed; an
    undefined stopTime is not checked); a refused setup leaves the instance Instantiated."""
    r = instances[("plant", version)]

    def setup(t0: float, defined: int, t_stop: float) -> int:
        r.renew()
        if version == 2:
            return r.dll.fmi2SetupExperiment(r.c, 0, 0.0, t0, defined, t_stop)
        return r.dll.fmi3EnterInitializationMode(r.c, False, 0.0, t0, defined, t_stop)

    for t0, defined, t_stop, ok in ((math.nan, 0, 0.0, False), (math.inf, 0, 0.0, False),
                                    (1.0, 1, 0.5, False), (1.0, 1, math.nan, False),
                                    (1.0, 1, 1.0, True), (1.0, 0, 0.5, True),
                                    (1.0, 1, math.inf, True)):
        assert setup(t0, defined, t_stop) == (0 if ok else ERROR), (t0, defined, t_stop)
        if not ok:
            assert any(s == ERROR for s, _, _ in r.messages)
            assert r.enter(0.0) == 0  # still Instantiated
    cats = (c_char_p * 1)()
    assert _fn(r, "SetDebugLogging")(r.c, 1, 2, None) == ERROR  # NULL categories, n > 0
    assert _fn(r, "SetDebugLogging")(r.c, 1, 1, cats) == ERROR  # a NULL category


def test_instantiate_needs_memory_callbacks_fmi2(instances: dict) -> None:
    """FMI 2: allocateMemory and freeMemory are required (canNotUseMemoryManagementFunctions =
    false): Instantiate returns NULL after logging; a NULL GUID is refused too."""
    from fmpy.fmi2 import fmi2CallbackFunctions

    r = instances[("plant", 2)]
    r.renew()
    for missing in ("allocateMemory", "freeMemory"):
        cb = fmi2CallbackFunctions()
        for field in ("logger", "allocateMemory", "freeMemory", "stepFinished",
                      "componentEnvironment"):
            setattr(cb, field, getattr(r.cb, field))
        setattr(cb, missing, type(getattr(r.cb, missing))())
        r.messages.clear()
        assert r.dll.fmi2Instantiate(b"m", 1, r.guid, None, byref(cb), 0, 1) is None
        assert [m for _, _, m in r.messages] == \
            ["fmi2Instantiate: allocateMemory and freeMemory are required"]
    r.messages.clear()
    assert r.dll.fmi2Instantiate(b"g", 1, None, None, byref(r.cb), 0, 1) is None
    assert any("GUID (null) does not match" in m for _, _, m in r.messages), r.messages


@pytest.mark.unit
@pytest.mark.parametrize("what", ["dependencies", "initial_dependencies"])
def test_unknown_dependency_is_a_description_error(what: str) -> None:
    from smfc_fmi.errors import DescriptionError

    variables = [fmub._variable("u", 1, "input", "continuous", start=0.0),
                 fmub._variable("y", 2, "output", "continuous", initial="calculated",
                                **{what: ["u", "nope"]})]
    with pytest.raises(DescriptionError) as exc:
        fmub.render_model_description(model_name="m", model_identifier="m", guid="{g}",
                                       description="", variables=variables, source_files=[])
    assert (exc.value.field, exc.value.value) == (f"variable[y].{what}", "nope")


@pytest.mark.unit
def test_output_dependencies_follow_the_signals(pendulum_plans: dict) -> None:
    """Through fuzzy systems and signals: the fuzzy-gain controller's K reads |s| only."""
    deps = fmub.output_dependencies(pendulum_plans["fuzzy_gain"])
    via_s = ["theta", "dtheta", "theta_d", "dtheta_d"]
    assert deps["s"] == (via_s, [*via_s, "lam"])
    assert deps["K"] == (via_s, [*via_s, "lam"])
    assert deps["u"][0] == [*via_s, "ddtheta_d"]


def test_status_inquiries_fmi2(instances: dict) -> None:
    """Only fmi2LastSuccessfulTime (Real) and fmi2Terminated (Boolean) are answered; other
    kinds and NULL value pointers are Errors."""
    r = instances[("plant", 2)]
    r.renew()
    r.init()
    assert r.step(0.0, 0.25) == 0
    d, i = c_double(), c_int(7)
    assert r.dll.fmi2GetRealStatus(r.c, 2, byref(d)) == 0 and d.value == 0.25
    assert r.dll.fmi2GetBooleanStatus(r.c, 3, byref(i)) == 0 and i.value == 0
    for kind in (0, 1, 3):
        assert r.dll.fmi2GetRealStatus(r.c, kind, byref(d)) == ERROR
    for kind in (0, 1, 2):
        assert r.dll.fmi2GetBooleanStatus(r.c, kind, byref(i)) == ERROR
    assert r.dll.fmi2GetRealStatus(r.c, 2, None) == ERROR
    assert r.dll.fmi2GetBooleanStatus(r.c, 3, None) == ERROR
    assert sum("only fmi2" in m for _, _, m in r.messages) == 8


def test_instantiate_options_fmi3(instances: dict) -> None:
    """FMI 3: earlyReturnAllowed is accepted (doStep never returns early) and logged;
    required intermediate variables are ignored with a warning, none without."""
    from fmu_raw import NO_UPDATE

    r = instances[("plant", 3)]
    r.renew()
    inst = r.dll.fmi3InstantiateCoSimulation
    tok = r.token.encode()
    for early, n, want in ((False, 0, set()), (True, 0, {"earlyReturnAllowed"}),
                           (False, 2, {"2 required intermediate variables ignored"})):
        r.messages.clear()
        vrs = (c_uint * 2)(7, 8)
        c = inst(b"o", tok, None, False, True, False, early, vrs if n else None, n, None, r.cb,
                 NO_UPDATE)
        assert c is not None
        r.dll.fmi3FreeInstance(c)
        got = {w for w in ("earlyReturnAllowed", "2 required intermediate variables ignored")
               if any(w in m for _, _, m in r.messages)}
        assert got == want, r.messages
        assert all(s == 1 for s, _, m in r.messages if "intermediate" in m)


@pytest.mark.parametrize("version", VERSIONS)
def test_fmpy_simulate_continues_from_serialized_state(version: int, built: dict,
                                                       instances: dict) -> None:
    """fmpy.simulate_fmu(fmu_state=bytes) deserializes into a fresh instance and steps on
    without initialising (the issue-10 workflow): its first row is the saved state exactly,
    the rest follows an uninterrupted run (to rounding: fmpy's grid differs in the last bits)."""
    import numpy as np
    from fmpy import simulate_fmu

    f = built[("plant", version)]
    r = instances[("plant", version)]
    h, n = 0.01, 25
    r.renew()
    r.init()
    for k in range(n):
        assert r.step(k * h, h) == 0
    saved = r.get(["theta", "dtheta"])[1]
    blob = _serialized(r)
    whole = simulate_fmu(str(f.path), start_time=0.0, stop_time=0.5, output_interval=h,
                         output=["theta", "dtheta"])
    resumed = simulate_fmu(str(f.path), start_time=n * h, stop_time=0.5, output_interval=h,
                           output=["theta", "dtheta"], fmu_state=blob)
    assert len(resumed) == len(whole) - n == 26
    assert [resumed["theta"][0], resumed["dtheta"][0]] == saved
    for name in ("theta", "dtheta"):
        np.testing.assert_allclose(resumed[name], whole[name][n:], rtol=1e-12, atol=0)


@pytest.fixture(scope="module")
def no_fire_plan() -> Any:
    """A controller whose only rule fires for x in (0, 0.5): x = 1.5 fires nothing."""
    import smfc_fmi as sf

    fs = sf.FuzzySystem("g", [sf.Variable("x", (0, 2), {"A": sf.Triangle(0, 0.25, 0.5)})],
                        rules=[sf.Rule(("A",), 1.0)])
    c = sf.Controller("nofire", sample_time=1e-3)
    c.output("y", c.signal("y", fs(c.input("x"))))
    return c.lower()


@pytest.mark.parametrize("version", VERSIONS)
def test_no_fire_step_is_ok_and_logged(version: int, no_fire_plan: Any,
                                       tmp_path: Path) -> None:
    """A step in which a fuzzy system fires no rule is OK, outputs its no_fire value and
    logs the event under logEvents (only when that category is on)."""
    from fmpy import extract

    path = fmub.controller_fmu(no_fire_plan, "float64", version)
    r = raw(version, path, extract(str(path), str(tmp_path / "fmu")))
    try:
        r.init({"x": 0.25})
        assert r.step(0.0, 1e-3) == 0 and r.get(["y"]) == (0, [1.0])
        r.messages.clear()
        assert r.set({"x": 1.5}) == 0
        assert r.step(1e-3, 1e-3) == 0 and r.get(["y"]) == (0, [0.0])  # no_fire = 0
        assert [(s, c) for s, c, m in r.messages if "no firing rule" in m] == \
            [(0, "logEvents")]
        assert _fn(r, "SetDebugLogging")(r.c, 0, 0, None) == 0
        r.messages.clear()
        assert r.step(2e-3, 1e-3) == 0 and r.messages == []
    finally:
        r.free()
