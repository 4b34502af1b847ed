"""From a case artifact and settings to the compiled engine's Model, initialised at t = 0.

Initialisation follows docs/models.md section 9: machines from the power flow (giving Efd0 and
Pm0), exciters, governors, static loads to admittances, A/C motors with their anchor
admittance; then one network solution, which must reproduce the power flow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial

import numpy as np

from safeshed.case.artifact import Case
from safeshed.case.network import MOTOR
from safeshed.errors import InputError
from safeshed.linalg import angle, complex_from, inverse, magnitude
from safeshed.settings.simulation import SimulationSettings
from safeshed.sim import acmotor as am
from safeshed.sim import exciters as ex
from safeshed.sim import exdc1 as xd
from safeshed.sim import gensal as gs
from safeshed.sim import governors as gv
from safeshed.sim import machines as mc
from safeshed.sim import model as md
from safeshed.sim import network as nw
from safeshed.sim import wsieg1 as wg
from safeshed.sim.blocks import warn_init_flags

_GOVERNORS = {  # engine slot: ({model: pack}, init, N_STATES, N_PARAMS, offset index, messages)
    "TGOV1": ({"TGOV1": gv.pack_tgov1}, gv.tgov1_init, gv.TGOV1_N_STATES, gv.TGOV1_N_PARAMS,
              md.OFF_TG, gv.TGOV1_FLAG_MESSAGES),
    # WSIEG1 runs in the IEEEG1 kernels (safeshed.sim.wsieg1)
    "IEEEG1": ({"IEEEG1": gv.pack_ieeeg1, "WSIEG1": wg.pack_wsieg1}, gv.ieeeg1_init,
               gv.IEEEG1_N_STATES, gv.IEEEG1_N_PARAMS, md.OFF_G1, gv.IEEEG1_FLAG_MESSAGES),
    "GAST": ({"GAST": gv.pack_gast}, gv.gast_init, gv.GAST_N_STATES, gv.GAST_N_PARAMS,
             md.OFF_GA, gv.GAST_FLAG_MESSAGES),
    "IEESGO": ({"IEESGO": gv.pack_ieesgo}, gv.ieesgo_init, gv.IEESGO_N_STATES,
               gv.IEESGO_N_PARAMS, md.OFF_SG, gv.IEESGO_FLAG_MESSAGES),
}


@dataclass(frozen=True)
class Layout:
    """Names for the rows of the Model's arrays, for building trajectories and reports."""

    genrou_bus: np.ndarray  # bus numbers
    gencls_bus: np.ndarray
    motor_bus: np.ndarray
    controlled_bus: np.ndarray
    bus: np.ndarray


# Machine models packed into the rows of one engine table: model -> pack. GENSAL runs in the
# GENROU kernels (safeshed.sim.gensal).
_GENROU_FAMILY = {"GENROU": mc.pack_genrou, "GENSAL": gs.pack_gensal}
# Exciter models in the rows of the IEEET1 table (safeshed.sim.exdc1).
_IEEET1_FAMILY = {"IEEET1": ex.pack_ieeet1, "EXDC1": xd.pack_exdc1}


def _machine_records(case: Case, models, base_rule: str = "psse") -> list[tuple[int, dict]]:
    """The records of ``models`` with their generator's data; ``base_rule`` gives their MVA
    base (mc.machine_base_mva)."""
    net = case.network
    by_gen = {(int(net.bus[b]), str(g)): k
              for k, (b, g) in enumerate(zip(net.gen_bus, net.gen_id, strict=True))}
    out = []
    for record in case.dynamics["machines"]:
        model = record["model"]
        if model not in models:
            continue
        k = by_gen[(record["gen_bus"], record["gen_id"])]
        mbase_mva = mc.machine_base_mva(float(net.gen_mbase_mva[k]),
                                        abs(complex(case.gen_p_mw[k], case.gen_q_mvar[k])),
                                        base_rule)
        out.append((k, dict(record["params"], model=model, mbase_mva=mbase_mva,
                            r_source_pu=net.gen_r_source_pu[k],
                            x_source_pu=net.gen_x_source_pu[k])))
    return out


def assemble(case: Case, settings: SimulationSettings, fault_bus: int | None = None
             ) -> tuple[md.Model, Layout]:
    net = case.network
    base = net.base_mva
    v0 = case.v0
    n = net.n_bus
    min_lag = 2.0 * settings.step_s
    s_gen = complex_from(case.gen_p_mw / base, case.gen_q_mvar / base)

    genrou = _machine_records(case, _GENROU_FAMILY, settings.machine_base_rule)
    gencls = _machine_records(case, ("GENCLS",))
    gr_k = np.array([k for k, _ in genrou], dtype=np.int64)
    gc_k = np.array([k for k, _ in gencls], dtype=np.int64)
    gr_p = _pack_family({model: partial(pack, saturation=settings.machine_saturation)
                         for model, pack in _GENROU_FAMILY.items()},
                        [r for _, r in genrou], mc.GENROU_N_PARAMS)
    gc_p = mc.pack_gencls([r for _, r in gencls])
    gr_bus = net.gen_bus[gr_k]
    gc_bus = net.gen_bus[gc_k]
    torque_form = 1.0 if settings.swing_equation == "torque" else 0.0
    gr_p[:, mc.GENROU_TORQUE_FORM] = torque_form
    gc_p[:, mc.GENCLS_TORQUE_FORM] = torque_form
    x_gr, efd0, pm0 = mc.genrou_init(gr_p, v0[gr_bus].astype(complex), s_gen[gr_k], base)
    x_gc, gc_pm0 = mc.gencls_init(gc_p, v0[gc_bus].astype(complex), s_gen[gc_k], base)
    _check_time_constants(gr_p, min_lag)

    row_of = {(int(net.bus[net.gen_bus[k]]), str(net.gen_id[k])): i for i, k in enumerate(gr_k)}
    exc = case.dynamics["exciters"]
    ex_gen = np.array([row_of[(r["gen_bus"], r["gen_id"])] for r in exc], dtype=np.int64)
    ex_p = _pack_family({model: partial(pack, min_lag_s=min_lag)
                         for model, pack in _IEEET1_FAMILY.items()},
                        [dict(r["params"], model=r["model"]) for r in exc], ex.IEEET1_N_PARAMS)
    x_ex, ex_vref, flags = ex.ieeet1_init(ex_p, efd0[ex_gen], magnitude(v0[gr_bus][ex_gen]))
    for model in _IEEET1_FAMILY:
        rows = [k for k, r in enumerate(exc) if r["model"] == model]
        warn_init_flags(model, flags[rows], ex.IEEET1_FLAG_MESSAGES)

    gov = {}
    for slot, (packs, init, n_states, n_params, _, messages) in _GOVERNORS.items():
        records = [r for r in case.dynamics["governors"] if r["model"] in packs]
        gen = np.array([row_of[(r["gen_bus"], r["gen_id"])] for r in records], dtype=np.int64)
        p = _pack_family({model: partial(pack, min_lag_s=min_lag) for model, pack in packs.items()},
                         [dict(r["params"], model=r["model"]) for r in records], n_params)
        if len(records):
            x0, pref, flags = init(p, pm0[gen])
            for model in packs:
                rows = [k for k, r in enumerate(records) if r["model"] == model]
                warn_init_flags(model, flags[rows], messages)
        else:
            x0, pref = np.zeros((0, n_states)), np.zeros(0)
        gov[slot] = (p, gen, pref, x0)

    y_base = case.ybus.toarray().astype(complex)
    y_base[gr_bus, gr_bus] += mc.genrou_admittance(gr_p, base)
    y_base[gc_bus, gc_bus] += mc.gencls_admittance(gc_p, base)

    loads = _loads(case, settings, y_base)
    motor_par = am.pack_acmotor_params(case.dynamics["motor"]["params"])
    mo_cst, mo_state, mo_bus = [], [], []
    for r in loads.motor_records:
        cst, state = am.init_acmotor(motor_par, float(net.load_p_mw[r]),
                                     float(net.load_q_mvar[r]), float(abs(v0[net.load_bus[r]])),
                                     base, settings.q0_rule, settings.b_restall,
                                     settings.motor_logic == "convergent",
                                     settings.contactor_rule, settings.motor_thermal)
        mo_cst.append(cst)
        mo_state.append(state)
        mo_bus.append(int(net.load_bus[r]))
        y_base[mo_bus[-1], mo_bus[-1]] += complex(cst[am.C_YA_RE], cst[am.C_YA_IM])

    mo_cst = np.array(mo_cst).reshape(len(mo_bus), am.N_CST)
    mo_state = np.array(mo_state).reshape(len(mo_bus), am.N_STATE)
    nl_bus = np.array(sorted(set(mo_bus) | set(loads.zs_bus)), dtype=np.int64)
    slot = {int(b): s for s, b in enumerate(nl_bus)}
    ctrl_bus = net.controlled_buses.astype(np.int64)
    ctrl_of = {int(b): k for k, b in enumerate(ctrl_bus)}
    ctrl_p_mw = np.array([net.load_p_mw[net.load_bus == b].sum() for b in ctrl_bus])
    ctrl_y_static = np.array([loads.y_static_z[b] for b in ctrl_bus], dtype=complex)

    blocks = [x_gr, x_gc, x_ex] + [gov[m][3] for m in _GOVERNORS] + [mo_state[:, :am.N_CONT]]
    sizes = [b.size for b in blocks]
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    x = np.concatenate([b.ravel() for b in blocks]).astype(float)
    dx = np.zeros_like(x)
    n_nl = len(nl_bus)
    n_gov_max = max([1] + [len(gov[m][1]) for m in gov] + [len(ex_gen)])
    ports = np.array(sorted(set(gr_bus.tolist()) | set(gc_bus.tolist()) | set(nl_bus.tolist())),
                     dtype=np.int64)
    z = inverse(y_base)
    n_src = len(gr_bus) + len(gc_bus) + n_nl
    zp_re, zp_im = np.zeros((n_src, len(ports))), np.zeros((n_src, len(ports)))
    nw.port_transfer(z, ports, gr_bus, gc_bus, nl_bus, zp_re, zp_im)
    fault = np.zeros(3, dtype=complex)
    if fault_bus is not None:
        fault[md.FAULT_Y] = settings.fault_admittance_pu
        fault[md.FAULT_BUS] = net.index_of(fault_bus)
    model = md.Model(
        h_s=settings.step_s,
        omega_b=2.0 * math.pi * net.frequency_hz,
        base_mva=base,
        net_tol_pu=settings.network_tolerance_pu,
        net_max_iter=settings.network_max_iterations,
        sync_limit_rad=math.radians(settings.sync_angle_spread_deg),
        stop_on_sync_loss=settings.stop_on_loss_of_sync,
        y_base=y_base,
        offsets=offsets,
        gr_p=gr_p, gr_bus=gr_bus, gr_efd0=efd0, gr_pm0=pm0,
        gc_p=gc_p, gc_bus=gc_bus, gc_pm0=gc_pm0,
        ex_p=ex_p, ex_gen=ex_gen, ex_vref=ex_vref,
        tg_p=gov["TGOV1"][0], tg_gen=gov["TGOV1"][1], tg_pref=gov["TGOV1"][2],
        g1_p=gov["IEEEG1"][0], g1_gen=gov["IEEEG1"][1], g1_pref=gov["IEEEG1"][2],
        ga_p=gov["GAST"][0], ga_gen=gov["GAST"][1], ga_pref=gov["GAST"][2],
        sg_p=gov["IEESGO"][0], sg_gen=gov["IEESGO"][1], sg_pref=gov["IEESGO"][2],
        nl_bus=nl_bus,
        ports=ports, nl_port=np.searchsorted(ports, nl_bus).astype(np.int64),
        mo_cst=mo_cst,
        mo_slot=np.array([slot[b] for b in mo_bus], dtype=np.int64),
        mo_ctrl=np.array([ctrl_of.get(b, -1) for b in mo_bus], dtype=np.int64),
        zs_slot=np.array([slot[b] for b in loads.zs_bus], dtype=np.int64),
        zs_ctrl=np.array([ctrl_of.get(b, -1) for b in loads.zs_bus], dtype=np.int64),
        zs_s0=loads.zs_s0, zs_v0=loads.zs_v0, zs_frac=loads.zs_frac,
        zs_vbreak=settings.impedance_below_pu,
        ctrl_bus=ctrl_bus, ctrl_y_static=ctrl_y_static, ctrl_p_mw=ctrl_p_mw,
        x=x, mo_state=mo_state, v=v0.astype(complex).copy(), z=z, zp_re=zp_re, zp_im=zp_im,
        y_delta=np.zeros(n, dtype=complex), ctrl_fon=np.ones(len(ctrl_bus)), fault=fault,
        f_bus=np.ones(n_nl), theta_prev=angle(v0[nl_bus]),
        status=np.array([md.OK, 0, -1, 0], dtype=np.int64),
        xs=_views(x, offsets, blocks), x_n=np.zeros_like(x), k1=np.zeros_like(x), dx=dx,
        dxs=_views(dx, offsets, blocks),
        gr_rot=np.zeros(len(gr_bus), dtype=complex),
        i_gr=np.zeros(len(gr_bus), dtype=complex), i_gc=np.zeros(len(gc_bus), dtype=complex),
        v_gr=np.zeros(len(gr_bus), dtype=complex), v_gc=np.zeros(len(gc_bus), dtype=complex),
        efd=np.zeros(len(gr_bus)), pm=np.zeros(len(gr_bus)), dw_buf=np.zeros(n_gov_max),
        out_buf=np.zeros(n_gov_max), vt_buf=np.zeros(n_gov_max),
        nl_v=np.zeros(n_nl, dtype=complex), nl_vlin=np.zeros(n_nl, dtype=complex),
        nl_j=np.zeros(n_nl, dtype=complex),
        nl_jac=np.zeros((n_nl, 2, 2)), nl_a=np.zeros((2 * n_nl, 2 * n_nl)),
        nl_rhs=np.zeros(2 * n_nl), mo_vmag=np.zeros((len(mo_bus), 2)),
        vp_re=np.zeros(len(ports)), vp_im=np.zeros(len(ports)),
    )
    layout = Layout(genrou_bus=net.bus[gr_bus], gencls_bus=net.bus[gc_bus],
                    motor_bus=net.bus[np.array(mo_bus, dtype=np.int64)],
                    controlled_bus=net.bus[ctrl_bus], bus=net.bus)
    return model, layout


def _pack_family(packs: dict, records: list[dict], n_params: int) -> np.ndarray:
    """One table of the records of a model family, in their order, each row packed by its
    model's pack (all of one model at once, so that a one-model case packs as before)."""
    table = np.zeros((len(records), n_params))
    for model, pack in packs.items():
        rows = [k for k, r in enumerate(records) if r["model"] == model]
        if rows:
            table[rows] = pack([records[k] for k in rows])
    return table


def _views(x: np.ndarray, offsets: np.ndarray, blocks: list[np.ndarray]) -> tuple:
    """2-D views of the flat state vector x, one per model block, rows = units."""
    return tuple(x[offsets[k]:offsets[k + 1]].reshape(b.shape) for k, b in enumerate(blocks))


@dataclass(frozen=True)
class _Loads:
    y_static_z: np.ndarray  # constant-impedance static admittance per bus
    motor_records: list[int]
    zs_bus: list[int]
    zs_s0: np.ndarray
    zs_v0: np.ndarray
    zs_frac: np.ndarray


def _loads(case: Case, settings: SimulationSettings, y_base: np.ndarray) -> _Loads:
    """Static loads into Y (impedance part) and the non-impedance parts as injections."""
    net = case.network
    vm0 = magnitude(case.v0)
    y_static_z = np.zeros(net.n_bus, dtype=complex)
    z_p = 1.0 - settings.static_p_current - settings.static_p_power
    z_q = 1.0 - settings.static_q_current - settings.static_q_power
    frac = [settings.static_p_current, settings.static_p_power, settings.static_q_current,
            settings.static_q_power]
    motor_records, zs_bus, zs_s0, zs_v0 = [], [], [], []
    for r in range(len(net.load_bus)):
        b = int(net.load_bus[r])
        s = complex(net.load_p_mw[r] / net.base_mva, net.load_q_mvar[r] / net.base_mva)
        if net.load_kind[r] == MOTOR and settings.motors and b in set(net.motor_buses.tolist()):
            motor_records.append(r)
            continue
        y_static_z[b] += complex(z_p * s.real, -z_q * s.imag) / float(vm0[b]) ** 2
        if any(frac):
            zs_bus.append(b)
            zs_s0.append(s)
            zs_v0.append(vm0[b])
    y_base[np.arange(net.n_bus), np.arange(net.n_bus)] += y_static_z
    return _Loads(y_static_z, motor_records, zs_bus, np.array(zs_s0, dtype=complex),
                  np.array(zs_v0, dtype=float),
                  np.tile(np.array(frac, dtype=float), (len(zs_bus), 1)))


def _check_time_constants(gr_p: np.ndarray, min_lag_s: float) -> None:
    for column, name in ((mc.GENROU_TD0PP_S, "td0pp_s"), (mc.GENROU_TQ0PP_S, "tq0pp_s")):
        short = gr_p[:, column] < min_lag_s
        if short.any():
            raise InputError(f"GENROU {name} = {gr_p[short, column].min()} s is below twice the "
                             f"step ({min_lag_s} s): explicit integration would be unstable; "
                             "use a smaller simulation.step_s", field="simulation.step_s")

