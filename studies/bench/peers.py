"""Peer runners for benchmarking SISO H-infinity mixed-sensitivity synthesis.

Each runner solves   min_K || [W1 S; W2 K S; W3 T] ||_inf   with a third-party
tool and returns that tool's controller (state space) so that our own toolkit
can re-certify it.  Nothing the peer reports (gamma, "success") is trusted.

Conventions (both peers, checked against their sources):
  * S = 1/(1 + G K), T = G K S: K is a standard negative-feedback controller,
    u = K e with e = r - y.  Closed-loop characteristic polynomial is
    den_G * den_K + num_G * num_K.
  * plant and weights are (num, den) coefficient sequences, highest power
    first; a weight of None means "no such block".
  * mixsyn (SLICOT SB10AD underneath both) needs the generalized plant's
    imaginary-axis modes stabilisable and detectable, which a plant's
    integrators are not: each plant pole on the imaginary axis is moved to
    Re = -AXIS_SHIFT (the peer solves that perturbed problem; its controller
    is certified on the exact one).

Import-time dependencies: numpy + stdlib only.  python-control/slycot are only
imported inside a child interpreter; Octave is only run as a subprocess.
"""
from __future__ import annotations

import functools
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass

import numpy as np

__all__ = [
    "PeerResult",
    "octave_available",
    "python_control_mixsyn",
    "octave_mixsyn",
]

PY_PEER = "python-control mixsyn"
#: Real part (rad/s) given to the plant's imaginary-axis poles before a peer's mixsyn (module docstring).
AXIS_SHIFT = 1e-4
OCT_PEER = "octave mixsyn"


@dataclass(frozen=True)
class PeerResult:
    peer: str  # "python-control mixsyn" / "octave mixsyn"
    status: str  # "ok", "failed", "timeout", "unavailable"
    message: str  # one line: error text, or "" when ok
    gamma_reported: float | None  # the peer's own gamma (not to be trusted)
    a: tuple | None
    b: tuple | None
    c: tuple | None
    d: tuple | None
    seconds: float

    def matrices(self):
        """(A, B, C, D) as float ndarrays with correct shapes (SISO), or None."""
        if self.status != "ok" or self.d is None:
            return None
        D = np.array(self.d, dtype=float).reshape(len(self.d), -1)
        n = len(self.a)
        A = np.array(self.a, dtype=float).reshape(n, n)
        B = np.array(self.b, dtype=float).reshape(n, D.shape[1])
        C = np.array(self.c, dtype=float).reshape(D.shape[0], n)
        return A, B, C, D


# --------------------------------------------------------------------------- helpers


def _one_line(text: str, limit: int = 400) -> str:
    s = " ".join(str(text).split())
    return s if len(s) <= limit else s[: limit - 3] + "..."


def _clean_tf(tf, name: str):
    """Validate a (num, den) pair -> (list[float], list[float]); raises ValueError."""
    if tf is None:
        return None
    try:
        num, den = tf
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a (num, den) pair")
    num = [float(x) for x in np.atleast_1d(np.asarray(num, dtype=float)).ravel()]
    den = [float(x) for x in np.atleast_1d(np.asarray(den, dtype=float)).ravel()]
    if not all(math.isfinite(x) for x in num + den):
        raise ValueError(f"{name} has non-finite coefficients")
    # strip leading zeros (keep at least one coefficient)
    while len(num) > 1 and num[0] == 0.0:
        num.pop(0)
    while len(den) > 1 and den[0] == 0.0:
        den.pop(0)
    if den == [0.0]:
        raise ValueError(f"{name} has a zero denominator")
    if len(num) > len(den):
        raise ValueError(f"{name} is improper")
    return num, den


def _shift_axis_poles(pair):
    """The plant (num, den) with each imaginary-axis root of den moved to Re = -AXIS_SHIFT."""
    num, den = pair
    roots = np.roots(den) if len(den) > 1 else np.zeros(0, dtype=complex)
    on_axis = np.abs(roots.real) <= 1e-8 * (1.0 + np.abs(roots))
    if not np.any(on_axis):
        return pair
    roots = np.where(on_axis, -AXIS_SHIFT + 1j * roots.imag, roots)
    return num, [float(x) for x in den[0] * np.real(np.poly(roots))]


def _mat_to_tuple(M) -> tuple:
    M = np.asarray(M, dtype=float)
    if M.ndim != 2:
        M = M.reshape(M.shape[0] if M.ndim else 1, -1)
    return tuple(tuple(float(x) for x in row) for row in M)


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError, OSError):
        try:
            proc.kill()
        except OSError:
            pass


def _run_limited(cmd, *, stdin_text: str | None, timeout: float, cwd=None):
    """Run cmd in its own process group; returns (rc, stdout, stderr, timed_out)."""
    proc = subprocess.Popen(
        cmd,
        stdin=subprocess.PIPE if stdin_text is not None else subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=cwd,
        start_new_session=True,
    )
    try:
        out, err = proc.communicate(input=stdin_text, timeout=timeout)
        return proc.returncode, out, err, False
    except subprocess.TimeoutExpired:
        _kill_group(proc)
        try:
            out, err = proc.communicate(timeout=5)
        except subprocess.TimeoutExpired:
            out, err = "", ""
        return None, out or "", err or "", True


def _result(peer, status, message, t0, gamma=None, abcd=(None, None, None, None)):
    a, b, c, d = abcd
    return PeerResult(peer, status, _one_line(message), gamma, a, b, c, d,
                      time.perf_counter() - t0)


# --------------------------------------------------------------------------- python-control

# Runs in a fresh interpreter.  Input: JSON on stdin; output: one marker line.
_PY_CHILD = r"""
import json, sys, warnings
MARK = "@@PEER_RESULT@@"
def emit(obj):
    sys.stdout.write("\n" + MARK + json.dumps(obj) + "\n"); sys.stdout.flush()
spec = json.loads(sys.stdin.read())
try:
    import numpy as np
    import control
    import slycot  # noqa: F401  (mixsyn needs slycot's sb10ad)
except Exception as e:
    emit({"status": "unavailable", "message": "%s: %s" % (type(e).__name__, e)})
    sys.exit(0)
try:
    def mk(p):
        if p is None:
            return None
        return control.ss(control.tf(p[0], p[1]))
    G = mk(spec["plant"])
    w = [mk(spec[k]) for k in ("w1", "w2", "w3")]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        K, CL, info = control.mixsyn(G, w[0], w[1], w[2])
    def m(x):
        x = np.asarray(x, dtype=float)
        return [list(map(float, r)) for r in x]
    gam = float(info[0])
    n = K.A.shape[0]
    emit({"status": "ok", "gamma": gam, "n": n,
          "a": m(K.A.reshape(n, n)), "b": m(K.B.reshape(n, -1)),
          "c": m(K.C.reshape(-1, n)), "d": m(K.D)})
except Exception as e:
    emit({"status": "failed", "message": "%s: %s" % (type(e).__name__, e)})
"""

_MARK = "@@PEER_RESULT@@"


def python_control_mixsyn(plant, w1=None, w2=None, w3=None, *, timeout=30.0) -> PeerResult:
    """control.mixsyn(G, w1, w2, w3) in a killable child interpreter."""
    t0 = time.perf_counter()
    try:
        spec = {"plant": _shift_axis_poles(_clean_tf(plant, "plant")), "w1": _clean_tf(w1, "w1"),
                "w2": _clean_tf(w2, "w2"), "w3": _clean_tf(w3, "w3")}
    except ValueError as e:
        return _result(PY_PEER, "failed", f"bad input: {e}", t0)
    if spec["w1"] is None and spec["w2"] is None and spec["w3"] is None:
        return _result(PY_PEER, "failed", "bad input: all weights are None", t0)
    try:
        rc, out, err, timed_out = _run_limited(
            [sys.executable, "-c", _PY_CHILD], stdin_text=json.dumps(spec), timeout=timeout)
    except OSError as e:
        return _result(PY_PEER, "unavailable", f"cannot start python: {e}", t0)
    if timed_out:
        return _result(PY_PEER, "timeout", f"killed after {timeout:g} s", t0)
    payload = None
    for line in out.splitlines():
        if line.startswith(_MARK):
            payload = line[len(_MARK):]
    if payload is None:
        tail = (err.strip().splitlines() or ["no output"])[-1]
        return _result(PY_PEER, "failed", f"child exited rc={rc}: {tail}", t0)
    try:
        obj = json.loads(payload)
    except json.JSONDecodeError as e:
        return _result(PY_PEER, "failed", f"unparsable child output: {e}", t0)
    if obj.get("status") != "ok":
        return _result(PY_PEER, obj.get("status", "failed"), obj.get("message", "?"), t0)
    abcd = tuple(_mat_to_tuple(np.array(obj[k], dtype=float).reshape(shape))
                 for k, shape in (("a", (obj["n"], obj["n"])), ("b", (obj["n"], -1)),
                                  ("c", (-1, obj["n"])), ("d", (1, 1))))
    return _result(PY_PEER, "ok", "", t0, gamma=float(obj["gamma"]), abcd=abcd)


# --------------------------------------------------------------------------- Octave


def _octave_exe():
    return shutil.which("octave-cli") or shutil.which("octave")


@functools.lru_cache(maxsize=1)
def octave_available() -> bool:
    """True if octave-cli runs and `pkg load control` provides mixsyn."""
    exe = _octave_exe()
    if exe is None:
        return False
    try:
        rc, out, _err, to = _run_limited(
            [exe, "--no-gui", "--norc", "--quiet", "--eval",
             "pkg load control; printf('@@OK%d\\n', exist('mixsyn'))"],
            stdin_text=None, timeout=60)
    except OSError:
        return False
    return (not to) and any(l.strip() in ("@@OK2", "@@OK3") for l in out.splitlines())


def _oct_vec(xs) -> str:
    return "[" + " ".join("%.17g" % float(x) for x in xs) + "]"


def _oct_tf(p) -> str:
    if p is None:
        return "[]"
    return "tf(%s, %s)" % (_oct_vec(p[0]), _oct_vec(p[1]))


_OCT_TEMPLATE = """\
pkg load control
G  = {G};
W1 = {W1};
W2 = {W2};
W3 = {W3};
function peer_mat(tag, M)
  printf('@@%s %d %d', tag, rows(M), columns(M));
  printf(' %.17g', M.');
  printf('\\n');
end
try
  [K, N, gam] = mixsyn(G, W1, W2, W3);
  [ka, kb, kc, kd] = ssdata(K);
  printf('@@GAMMA %.17g\\n', gam);
  peer_mat('A', ka); peer_mat('B', kb); peer_mat('C', kc); peer_mat('D', kd);
  printf('@@DONE\\n');
catch err
  msg = strrep(strrep(err.message, "\\n", " "), "\\r", " ");
  printf('@@ERROR %s\\n', msg);
end
"""


def _parse_oct_mat(line: str) -> np.ndarray:
    parts = line.split()
    r, c = int(parts[1]), int(parts[2])
    vals = [float(v) for v in parts[3:]]  # float() accepts Inf/NaN/-Inf
    if len(vals) != r * c:
        raise ValueError(f"{parts[0]}: expected {r*c} values, got {len(vals)}")
    return np.array(vals, dtype=float).reshape(r, c)


def octave_mixsyn(plant, w1=None, w2=None, w3=None, *, timeout=60.0) -> PeerResult:
    """octave-control's [K, N, gamma] = mixsyn(G, W1, W2, W3) via octave-cli."""
    t0 = time.perf_counter()
    try:
        P = _shift_axis_poles(_clean_tf(plant, "plant"))
        W = [_clean_tf(w, n) for w, n in ((w1, "w1"), (w2, "w2"), (w3, "w3"))]
    except ValueError as e:
        return _result(OCT_PEER, "failed", f"bad input: {e}", t0)
    if all(w is None for w in W):
        return _result(OCT_PEER, "failed", "bad input: all weights are None", t0)
    exe = _octave_exe()
    if exe is None:
        return _result(OCT_PEER, "unavailable", "octave-cli not found on PATH", t0)
    script = _OCT_TEMPLATE.format(G=_oct_tf(P), W1=_oct_tf(W[0]), W2=_oct_tf(W[1]),
                                  W3=_oct_tf(W[2]))
    with tempfile.TemporaryDirectory(prefix="peer_oct_") as td:
        path = os.path.join(td, "peer_mixsyn.m")
        with open(path, "w") as fh:
            fh.write(script)
        try:
            rc, out, err, timed_out = _run_limited(
                [exe, "--no-gui", "--norc", "--quiet", path], stdin_text=None,
                timeout=timeout, cwd=td)
        except OSError as e:
            return _result(OCT_PEER, "unavailable", f"cannot start octave: {e}", t0)
    if timed_out:
        return _result(OCT_PEER, "timeout", f"killed after {timeout:g} s", t0)
    tags = {}
    for line in out.splitlines():
        if line.startswith("@@"):
            tag = line[2:].split(" ", 1)[0]
            tags[tag] = line
    if "ERROR" in tags:
        msg = tags["ERROR"][len("@@ERROR "):]
        if "package" in msg and "control" in msg and "pkg" in msg:
            return _result(OCT_PEER, "unavailable", msg, t0)
        return _result(OCT_PEER, "failed", msg, t0)
    if "DONE" not in tags:
        lines = [l for l in err.strip().splitlines()
                 if "ignoring const execution_exception" not in l]
        tail = lines[-1] if lines else "no output"
        status = "unavailable" if "pkg" in tail and "control" in tail else "failed"
        return _result(OCT_PEER, status, f"octave rc={rc}: {tail}", t0)
    try:
        gam = float(tags["GAMMA"].split()[1])
        A, B, C, D = (_parse_oct_mat(tags[k]) for k in ("A", "B", "C", "D"))
    except (KeyError, ValueError, IndexError) as e:
        return _result(OCT_PEER, "failed", f"unparsable octave output: {e}", t0)
    n = A.shape[0]
    B = B.reshape(n, D.shape[1]) if n else np.zeros((0, D.shape[1]))
    C = C.reshape(D.shape[0], n) if n else np.zeros((D.shape[0], 0))
    abcd = tuple(_mat_to_tuple(M) for M in (A, B, C, D))
    return _result(OCT_PEER, "ok", "", t0, gamma=gam, abcd=abcd)
