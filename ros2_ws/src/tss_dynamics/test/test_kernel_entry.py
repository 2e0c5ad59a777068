"""The plain-tuple entry points (tss_dynamics.kernel_entry) agree with the named tuples
of tss_dynamics.kernel_inputs and with the kernels they wrap."""

import inspect

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics.ancf import AncfModel
from tss_dynamics.assembly import assemble_system
from tss_dynamics.banded import LDAB
from tss_dynamics.integrator import controls, hht_steps
from tss_dynamics.kernel_entry import (as_system, as_workspace, assemble_system_entry,
                                       hht_steps_entry, plain)
from tss_dynamics.kernel_inputs import (ST_STEPS, STATUS_DONE, Factorisation, State, SystemOut,
                                        Vectors, Weights)
from tss_dynamics.tether import MIN_WINCH_LENGTH_M, chain_workspace


@pytest.fixture(scope="module")
def model():
    """A short deploying tether (smoke scenario: 10 m, point-mass ends)."""
    return AncfModel(load_scenario("smoke"), initial_velocity=0.72)


def _same(rebuilt, original, where):
    """Same class and field names as ``original`` and the same leaves: equal scalars and
    the very same array memory (no copies)."""
    if isinstance(original, tuple):
        assert type(rebuilt) is type(original), where
        assert rebuilt._fields == original._fields, where
        for name, a, b in zip(original._fields, rebuilt, original):
            _same(a, b, f"{where}.{name}")
    elif isinstance(original, np.ndarray):
        assert isinstance(rebuilt, np.ndarray) and np.shares_memory(rebuilt, original), where
        assert rebuilt.shape == original.shape and rebuilt.dtype == original.dtype, where
    else:
        assert rebuilt == original and type(rebuilt) is type(original), where


def test_plain_keeps_the_field_order_and_shares_the_arrays(model):
    flat = plain(model._sys)
    assert type(flat) is tuple and type(flat[0]) is tuple
    assert flat[0] == tuple(model._sys.lay)
    assert flat[1] is model._sys.dyn and flat[2][0] is model._sys.tether.tp


def test_rebuilders_give_back_the_named_structures(model):
    _same(as_system(plain(model._sys)), model._sys, "System")
    ws = chain_workspace(model._gx.shape[0])
    _same(as_workspace(plain(ws)), ws, "ChainWorkspace")


@pytest.mark.parametrize("entry, kernel", [(hht_steps_entry, hht_steps),
                                           (assemble_system_entry, assemble_system)])
def test_entry_points_take_the_arguments_of_their_kernels(entry, kernel):
    assert (list(inspect.signature(entry.py_func).parameters)
            == list(inspect.signature(kernel.py_func).parameters))


def _leaves(value):
    """The arrays of a (nested) tuple, in order."""
    if isinstance(value, tuple):
        return [leaf for item in value for leaf in _leaves(item)]
    return [value]


def _copies(m):
    n = m.layout.size
    st = State(m.q.copy(), m.qd.copy(), m.qdd.copy(), m.fn.copy(), m.lengths.copy(),
               m._ngp_state.copy())
    fac = Factorisation(np.zeros((LDAB, n)), np.zeros(n, dtype=np.int64), np.zeros(12))
    return st, fac, m._sys._replace(bpar=m._sys.bpar.copy())


def test_entry_step_is_the_named_step_bit_for_bit(model):
    """Three steps through the entry point and through hht_steps itself, from copies of
    the same state: every state array and the statistics agree exactly."""
    # the pay-out of the model, no axial-force change limit (the start from an
    # unstretched tether pulls at once), the kept Jacobian reused across the steps
    ctl = controls(model.integrator, 1e9, 0.0, 0.0, 0.0, 0.72, 0.0)._replace(
        max_tension_change=0.0)
    results = []
    for call in ("named", "entry"):
        st, fac, sys = _copies(model)
        stats = np.zeros(8)
        if call == "named":
            status = hht_steps(sys, st, 0.0, 0.05, 3, ctl, fac, stats)
        else:
            status = hht_steps_entry(plain(sys), plain(st), 0.0, 0.05, 3, plain(ctl),
                                     plain(fac), stats)
        assert status == STATUS_DONE and stats[ST_STEPS] == 3.0
        results.append((st, fac, sys.bpar, stats))
    named, entry = (_leaves(r) for r in results)
    assert len(named) == len(entry) == 11
    for x, y in zip(named, entry):
        assert np.array_equal(x, y)
    assert not np.array_equal(results[0][0].q, model.q)     # the steps moved the state


def test_entry_assembly_is_the_named_assembly_bit_for_bit(model):
    n = model.layout.size
    outs = []
    for call in ("named", "entry"):
        out = SystemOut(np.zeros(n), np.zeros(n), np.zeros(n), np.zeros((LDAB, n)),
                        np.zeros_like(model._ngp_state))
        ws = chain_workspace(model._gx.shape[0])
        args = (Vectors(model.q, model.qd, model.qdd), model.lengths, 0.72, 0.0,
                Weights(1.0, 0.0, 0.0, 1.0), True, out, ws)
        if call == "named":
            assemble_system(model._sys, *args)
        else:
            assemble_system_entry(*plain((model._sys,) + args))
        outs.append(out)
    for x, y in zip(*outs):
        assert np.array_equal(x, y)
    assert np.abs(outs[0].fout).max() > 0.0


def test_advance_passes_the_controls_with_the_winch_command_of_the_call():
    """The plain Controls an advance hands to the kernel is ``controls(...)`` with the
    call's winch law in its three fields (AncfModel rebuilds it around them instead of
    ``Controls._replace``)."""
    m = AncfModel(load_scenario("smoke"), initial_velocity=0.72)
    m.advance(0.1, 0.7, -0.2)
    ts = m.scenario.tether
    expected = controls(m.integrator, ts.insert_length_m, ts.merge_length_m,
                        0.5 * MIN_WINCH_LENGTH_M)._replace(t_cmd=0.0, v_cmd=0.7, a_cmd=-0.2)
    assert m._ctl_plain == tuple(expected)
    assert [type(x) for x in m._ctl_plain] == [type(x) for x in expected]
