"""The engine's record: one ``Model`` namedtuple of arrays holds everything the stepping loop
touches (built by ``safeshed.sim.assemble``), so that loop is Numba code end to end; with it,
the status codes, the state layout and the handle Python passes to compiled code.

The engine is three modules: this record, the network solution (``safeshed.sim.network``)
and the time integration with its events (``safeshed.sim.integrator``). The model families'
equations are in ``machines``, ``exciters``, ``governors`` and ``acmotor``. A model that is a
special case of one of them has its own module and runs in its kernels, as rows of its table:
GENSAL in GENROU's (``gensal``), EXDC1 in IEEET1's (``exdc1``), WSIEG1 in IEEEG1's (``wsieg1``);
``safeshed.sim.assemble`` registers which model packs into which table.
"""

from __future__ import annotations

from collections import namedtuple
from types import SimpleNamespace

import numba
import numpy as np
from numba import njit, types
from numba.experimental import structref

# Status codes (Model.status[ST_CODE]).
OK = 0
DIVERGED = 1  # a state or voltage became NaN or infinite
NETWORK_FAILED = 2  # the nonlinear network solution did not converge
LOST_SYNCHRONISM = 3  # rotor-angle spread beyond the threshold, with stop_on_loss_of_sync
STATUS_NAMES = {OK: "ok", DIVERGED: "diverged", NETWORK_FAILED: "network solution failed",
                LOST_SYNCHRONISM: "lost synchronism"}

# Model.status entries.
ST_CODE = 0
ST_STEP = 1  # steps taken since reset
ST_SYNC_LOST_STEP = 2  # first step at which the angle spread passed the threshold, -1 if never
ST_NET_ITER_MAX = 3  # most Newton iterations one network solution took
ST_LEN = 4

# Model.offsets: where each model's states sit in the flat state vector x.
OFF_GR, OFF_GC, OFF_EX, OFF_TG, OFF_G1, OFF_GA, OFF_SG, OFF_MO, OFF_END = range(9)

Model = namedtuple(
    "Model",
    [
        # constants
        "h_s", "omega_b", "base_mva", "net_tol_pu", "net_max_iter", "sync_limit_rad",
        "stop_on_sync_loss", "y_base", "offsets",
        "gr_p", "gr_bus", "gr_efd0", "gr_pm0",
        "gc_p", "gc_bus", "gc_pm0",
        "ex_p", "ex_gen", "ex_vref",
        "tg_p", "tg_gen", "tg_pref", "g1_p", "g1_gen", "g1_pref",
        "ga_p", "ga_gen", "ga_pref", "sg_p", "sg_gen", "sg_pref",
        "nl_bus", "ports", "nl_port",
        "mo_cst", "mo_slot", "mo_ctrl",
        "zs_slot", "zs_ctrl", "zs_s0", "zs_v0", "zs_frac", "zs_vbreak",
        "ctrl_bus", "ctrl_y_static", "ctrl_p_mw",
        # state (mutated in place)
        "x", "mo_state", "v", "z", "zp_re", "zp_im", "y_delta", "ctrl_fon", "fault", "f_bus",
        "theta_prev", "status",
        # work arrays; xs and dxs: a 2-D view of x and of dx for each model (index OFF_*);
        # gr_rot: e^{j delta} of each GENROU at the last network solution's states
        "xs", "x_n", "k1", "dx", "dxs", "gr_rot", "i_gr", "i_gc", "v_gr", "v_gc", "efd", "pm",
        "dw_buf", "out_buf", "vt_buf", "nl_v", "nl_vlin", "nl_j", "nl_jac", "nl_a", "nl_rhs",
        # mo_vmag: each motor's |V| at the start of the step and at the predictor;
        # vp_re, vp_im: the port sums of _port_sums
        "mo_vmag", "vp_re", "vp_im",
    ],
)

# The arrays a run changes: a copy of them is the run's whole state (``Simulator.reset``
# restores them; ``save_state`` and ``load_state`` copy them to and from a ``StateBank``).
MUTABLE = ("x", "mo_state", "v", "z", "zp_re", "zp_im", "y_delta", "ctrl_fon", "fault",
           "f_bus", "theta_prev", "status", "nl_v", "nl_j", "gr_rot", "i_gr", "i_gc")

# Saved states: each array of MUTABLE with a leading slot axis.
StateBank = namedtuple("StateBank", MUTABLE)


def state_bank(m, n_slots: int) -> StateBank:
    """Room for ``n_slots`` saved states of ``m``."""
    return StateBank(*(np.empty((n_slots, *getattr(m, name).shape), getattr(m, name).dtype)
                       for name in MUTABLE))


@njit(cache=True)
def save_state(m, bank, slot):
    """Copy the state of ``m`` (every array of MUTABLE) to slot ``slot`` of ``bank``."""
    bank.x[slot] = m.x
    bank.mo_state[slot] = m.mo_state
    bank.v[slot] = m.v
    bank.z[slot] = m.z
    bank.zp_re[slot] = m.zp_re
    bank.zp_im[slot] = m.zp_im
    bank.y_delta[slot] = m.y_delta
    bank.ctrl_fon[slot] = m.ctrl_fon
    bank.fault[slot] = m.fault
    bank.f_bus[slot] = m.f_bus
    bank.theta_prev[slot] = m.theta_prev
    bank.status[slot] = m.status
    bank.nl_v[slot] = m.nl_v
    bank.nl_j[slot] = m.nl_j
    bank.gr_rot[slot] = m.gr_rot
    bank.i_gr[slot] = m.i_gr
    bank.i_gc[slot] = m.i_gc


@njit(cache=True)
def load_state(bank, slot, m):
    """Copy slot ``slot`` of ``bank`` into the state of ``m``: the run goes on from there as
    it went on from the saved state, bit for bit."""
    m.x[...] = bank.x[slot]
    m.mo_state[...] = bank.mo_state[slot]
    m.v[...] = bank.v[slot]
    m.z[...] = bank.z[slot]
    m.zp_re[...] = bank.zp_re[slot]
    m.zp_im[...] = bank.zp_im[slot]
    m.y_delta[...] = bank.y_delta[slot]
    m.ctrl_fon[...] = bank.ctrl_fon[slot]
    m.fault[...] = bank.fault[slot]
    m.f_bus[...] = bank.f_bus[slot]
    m.theta_prev[...] = bank.theta_prev[slot]
    m.status[...] = bank.status[slot]
    m.nl_v[...] = bank.nl_v[slot]
    m.nl_j[...] = bank.nl_j[slot]
    m.gr_rot[...] = bank.gr_rot[slot]
    m.i_gr[...] = bank.i_gr[slot]
    m.i_gc[...] = bank.i_gc[slot]


# Model.fault entries (complex array): admittance, bus index, on flag.
FAULT_Y, FAULT_BUS, FAULT_ON = 0, 1, 2

# zs_frac columns: shares of P and Q that are constant current and constant power.
ZS_P_I, ZS_P_P, ZS_Q_I, ZS_Q_P = 0, 1, 2, 3


# Reference counting. A compiled function increments and decrements the reference count of
# every array it receives (all of them for the Model, about 0.3 us) and of every view it
# makes, which is costly on the stepping path. The functions called once
# or more per step, here and in the model modules, are therefore compiled with
# ``_nrt=False`` (Numba's switch for its reference-counting runtime): they only read and
# write arrays their caller holds, and cannot allocate (Numba refuses to compile an
# allocation there, so a slice copy is written as a loop). advance, shed and set_fault,
# which allocate or call functions that do, keep the runtime; all of them can be called
# from Python. A call also copies its arguments, some 5 kB for the Model's array
# structures, so the functions that take the Model inside the step loop are inlined into
# their callers (``forceinline=True``, at the LLVM level).


# ---- calls from Python ---------------------------------------------------------------------
# Passing the Model from Python unboxes each of its arrays at every call; a ModelRef holds it
# behind one reference.
@structref.register
class _ModelRefType(types.StructRef):
    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class ModelRef(structref.StructRefProxy):
    """A Model (field ``m``) that Python hands to compiled code as one object."""


structref.define_proxy(ModelRef, _ModelRefType, ["m"])


@njit(cache=True)
def _new_model_ref(m):
    return ModelRef(m)  # compiled and cached here, not at each process's first ModelRef(m)


def model_ref(m):
    """ModelRef(m); with NUMBA_DISABLE_JIT=1 a plain object with the same ``m``."""
    return SimpleNamespace(m=m) if numba.config.DISABLE_JIT else _new_model_ref(m)
