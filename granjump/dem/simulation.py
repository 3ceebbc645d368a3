"""``Simulation``: the public face of the engine (docs/engine-api.md is its contract).

It owns the engine's arrays (one :class:`granjump.dem.state.EngineState`, rows named in
:mod:`granjump.dem.layout`), checks the inputs, calls the stepping kernel once per ``run``
and translates everything back to particle-id order.
"""

from __future__ import annotations

import math

import numpy as np

from granjump.dem import layout as L
from granjump.dem.contacts import Contacts
from granjump.dem.history import clear_pair_history
from granjump.dem.integrate import accelerations
from granjump.dem.material import ContactLaw
from granjump.dem.options import EngineOptions
from granjump.dem.readout import contact_table, contact_total, overlap_summary
from granjump.dem.state import EngineState, new_state
from granjump.dem.step import advance
from granjump.dem.threaded_step import advance_threaded
from granjump.dem.threads import get_threads, threaded
from granjump.dem.walls import W_KIND, pack_walls, unpack_walls, wall_overlaps
from granjump.errors import InputError, SimulationError

#: dt may be at most this fraction of the shortest undamped collision time π sqrt(m_eff / k_n)
MAX_DT_FRACTION_OF_TC = 1.0 / 5.0
#: and the dashpot's velocity decay per step c_n dt / m_eff must stay below this
MAX_DASHPOT_STEP = 1.0
#: initial history slots per grain (they grow when a grain owns more touching pairs)
INITIAL_SLOTS = 8
#: initial pair-list capacity per grain (it grows on demand)
INITIAL_PAIRS_PER_GRAIN = 4
_PERCENTILE = 99.0


def _as_xz(values, n: int, what: str) -> np.ndarray:
    arr = np.array(values, dtype=np.float64, copy=True)
    if arr.shape != (n, 2):
        raise InputError(f"{what} has shape {arr.shape}; expected ({n}, 2)")
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise InputError(f"{what}[{bad}] = {arr[bad].tolist()} is not finite")
    return arr


def _radii(values, n: int | None = None) -> np.ndarray:
    r = np.array(values, dtype=np.float64, copy=True).reshape(-1)
    if n is not None and r.shape != (n,):
        raise InputError(f"radii has shape {r.shape}; expected ({n},)")
    bad = np.flatnonzero(~(np.isfinite(r) & (r > 0.0)))
    if bad.size:
        raise InputError(f"radius of particle {int(bad[0])} = {r[bad[0]]} must be a finite number > 0")
    return r


class Simulation:
    """Spheres in the x–z plane with walls, one contact law, optional periodicity along x.

    Parameters
    ----------
    positions : (N, 2) float64, m.   radii : (N,) float64, m.
    law : ContactLaw.   walls : sequence of Wall.
    gravity : (g_x, g_z), m/s².   dt : time step, s (at most t_c/5, see ``collision_time``).
    periodic_x : None or (x_min, x_max).
    velocities : (N, 2) or None.   spins : (N,) ω_y or None.
    blocked : (N, 3) bool (x, z, spin locked: the velocity component keeps its value) or None.
    options : EngineOptions.
    """

    def __init__(
        self,
        positions,
        radii,
        law: ContactLaw,
        walls=(),
        gravity=(0.0, -9.81),
        dt: float = 3e-4,
        periodic_x=None,
        velocities=None,
        spins=None,
        blocked=None,
        options: EngineOptions = EngineOptions(),
    ):
        r = _radii(radii)
        n = r.shape[0]
        xz = _as_xz(positions, n, "positions")
        vel = np.zeros((n, 2)) if velocities is None else _as_xz(velocities, n, "velocities")
        spin = np.zeros(n) if spins is None else np.array(spins, dtype=np.float64).reshape(-1)
        if spin.shape != (n,) or not np.all(np.isfinite(spin)):
            raise InputError(f"spins must be {n} finite numbers")
        if blocked is None:
            free = np.ones((n, 3))
        else:
            b = np.asarray(blocked, dtype=bool)
            if b.shape != (n, 3):
                raise InputError(f"blocked has shape {b.shape}; expected ({n}, 3) for (x, z, spin)")
            free = (~b).astype(np.float64)
        walls_packed = self._setup(law, walls, gravity, dt, periodic_x, options)
        self._state = new_state(n, walls_packed, INITIAL_SLOTS, max(INITIAL_PAIRS_PER_GRAIN * n, 16))
        pf = self._pf
        pf[L.X], pf[L.Z] = xz[:, 0], xz[:, 1]
        self._set_radii_masses(slice(None), r)
        pf[L.FREEX], pf[L.FREEZ], pf[L.FREEW] = free[:, 0], free[:, 1], free[:, 2]
        self._check_scale()
        self._wrap_positions()
        self._check_wall_overlaps(np.arange(n))
        counters = self._state.counters
        counters[L.C_REBUILD] = 1
        counters[L.C_RESORT_INTERVAL] = int(options.resort_interval)
        counters[L.C_SINCE_SORT] = int(options.resort_interval)  # sort at the first rebuild
        self._worst = 0.0
        # leapfrog state: v_{-1/2} = v_0 − a_0 dt/2 with no contact force yet
        self._set_velocities(np.arange(n), vel, spin)

    # ------------------------------------------------------------------ set-up helpers
    def _setup(self, law, walls, gravity, dt, periodic_x, options):
        if not isinstance(law, ContactLaw):
            raise InputError(f"law = {law!r} is not a granjump.dem.ContactLaw")
        if not isinstance(options, EngineOptions):
            raise InputError(f"options = {options!r} is not a granjump.dem.EngineOptions")
        self.law = law
        self.options = options
        self.walls = list(walls)
        walls_packed = pack_walls(self.walls)
        g = np.asarray(gravity, dtype=np.float64).reshape(-1)
        if g.shape != (2,) or not np.all(np.isfinite(g)):
            raise InputError(f"gravity = {gravity!r} must be a finite 2-vector (g_x, g_z)")
        if not (math.isfinite(dt) and dt > 0.0):
            raise InputError(f"dt = {dt} must be a finite number > 0")
        self.gravity = (float(g[0]), float(g[1]))
        self.dt = float(dt)
        if periodic_x is None:
            self.periodic_x = None
        else:
            lo, hi = (float(v) for v in periodic_x)
            if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
                raise InputError(f"periodic_x = {periodic_x!r} must be (x_min, x_max) with x_min < x_max")
            self.periodic_x = (lo, hi)
        par = np.zeros(L.P_FIELDS)
        par[L.P_DT] = self.dt
        par[L.P_GX], par[L.P_GZ] = self.gravity
        par[L.P_KN] = law.normal_stiffness
        par[L.P_YOUNG] = law.young_modulus
        par[L.P_NU] = law.tangential_ratio
        par[L.P_DAMPING_RATIO] = law.damping_ratio
        par[L.P_MU] = law.friction
        par[L.P_SKIN] = options.skin * law.nominal_diameter
        par[L.P_MAXOV] = math.inf if options.max_overlap is None else options.max_overlap
        if self.periodic_x is not None:
            par[L.P_PERIODIC] = 1.0
            par[L.P_XMIN], par[L.P_XMAX] = self.periodic_x
        par[L.P_CUNDALL] = options.cundall_coefficient if options.cundall_damping else 0.0
        par[L.P_WALL_HALF_MASS] = float(options.yade_wall_mass)
        par[L.P_RADIUS_STIFF] = float(options.radius_stiffness)
        par[L.P_MIN_FRICTION] = float(options.min_friction)
        self._par = par
        return walls_packed

    # the state's arrays most used here
    @property
    def _pf(self) -> np.ndarray:
        return self._state.particle_fields

    @property
    def _pid(self) -> np.ndarray:
        return self._state.particle_id

    @property
    def _walls(self) -> np.ndarray:
        return self._state.walls

    def _set_radii_masses(self, rows, r):
        m = self.law.mass(r)
        self._pf[L.R, rows] = r
        self._pf[L.M, rows] = m
        self._pf[L.INVM, rows] = 1.0 / m
        self._pf[L.INVI, rows] = 1.0 / (0.4 * m * r * r)

    def _check_scale(self):
        """dt against the shortest collision time; the periodic box against the reach."""
        r = self._pf[L.R]
        if r.size == 0:
            return
        tc = self.collision_time
        if self.dt > MAX_DT_FRACTION_OF_TC * tc:
            raise InputError(
                f"dt = {self.dt:g} s is larger than t_c/5 = {MAX_DT_FRACTION_OF_TC * tc:g} s "
                f"(t_c = {tc:g} s for the smallest grains); production uses t_c/15"
            )
        omega0 = math.pi / tc
        if 2.0 * self.law.damping_ratio * omega0 * self.dt > MAX_DASHPOT_STEP:
            raise InputError(
                f"restitution e = {self.law.restitution} needs damping ratio {self.law.damping_ratio:.3g}, "
                f"too strong for dt = {self.dt:g} s (c_n dt / m_eff must stay below {MAX_DASHPOT_STEP}); "
                "raise e or lower dt"
            )
        if self.periodic_x is not None:
            reach = 2.0 * float(r.max()) + self._par[L.P_SKIN]
            length = self.periodic_x[1] - self.periodic_x[0]
            if length <= 2.0 * reach:
                raise InputError(
                    f"periodic length x_max - x_min = {length:g} m must exceed 2 (2 r_max + skin) = {2 * reach:g} m"
                )

    def _wrap_positions(self):
        if self.periodic_x is not None:
            lo, hi = self.periodic_x
            x = self._pf[L.X]
            x -= (hi - lo) * np.floor((x - lo) / (hi - lo))

    @property
    def _period(self) -> float:
        return 0.0 if self.periodic_x is None else self.periodic_x[1] - self.periodic_x[0]

    def _check_wall_overlaps(self, rows):
        if len(self.walls) == 0 or len(rows) == 0:
            return
        x, z, r = self._pf[L.X, rows], self._pf[L.Z, rows], self._pf[L.R, rows]
        for k in range(len(self.walls)):
            delta = wall_overlaps(self._walls[k], x, z, r, self._period)
            bad = np.flatnonzero(delta > 0.0)
            if bad.size:
                b = int(bad[0])
                name = self.walls[k].name or f"#{k}"
                raise InputError(
                    f"particle {int(self._pid[rows][b])} at ({x[b]:g}, {z[b]:g}) overlaps wall {name} "
                    f"by {delta[b]:g} m at the start; move it clear of the wall"
                )

    def _accelerations(self) -> np.ndarray:
        out = np.empty((self._pf.shape[1], 3))
        accelerations(self._pf, self._par, out)
        return out

    def _set_velocities(self, rows, vel, spin):
        """Store v_{-1/2} = v − a dt/2 for rows whose contact force is zero (a = free · g, damped)."""
        pf = self._pf
        pf[L.FX, rows] = 0.0
        pf[L.FZ, rows] = 0.0
        pf[L.TQ, rows] = 0.0
        half = 0.5 * self.dt
        lam = self._par[L.P_CUNDALL]
        for row, free, g, v in (
            (L.VX, L.FREEX, self.gravity[0], vel[:, 0]),
            (L.VZ, L.FREEZ, self.gravity[1], vel[:, 1]),
        ):
            a = pf[free, rows] * g
            a = a * (1.0 - lam * np.sign(a * v))  # Cundall's factor with v_n = v
            pf[row, rows] = v - half * a
        pf[L.W, rows] = spin

    def _rows(self) -> np.ndarray:
        """row_of_pid: internal row of each particle id."""
        rows = np.empty_like(self._pid)
        rows[self._pid] = np.arange(self._pid.size)
        return rows

    def _by_id(self, values: np.ndarray) -> np.ndarray:
        out = np.empty_like(values)
        out[self._pid] = values
        return out

    # ------------------------------------------------------------------ stepping
    def run(self, n_steps: int) -> None:
        """Advance ``n_steps`` time steps in one Numba call.

        Raises SimulationError (and stops after the offending step) when the run diverges (a
        non-finite value, a grain's centre at a wall's surface or through a segment, a grain's
        centre inside another grain; see :mod:`granjump.dem.forces`) or, if that option is
        set, on an overlap beyond ``options.max_overlap`` of the smaller radius.
        """
        if int(n_steps) != n_steps or n_steps < 0:
            raise InputError(f"n_steps = {n_steps} must be a whole number >= 0")
        status = np.zeros(L.S_FIELDS, dtype=np.int64)
        status_f = np.zeros(1)
        if threaded():
            out = advance_threaded(self._state, self._par, int(n_steps), status, status_f, get_threads())
        else:
            out = advance(self._state, self._par, int(n_steps), status, status_f)
        self._state, self._worst = out
        if any(w.moving for w in self.walls):
            self.walls = unpack_walls(self._walls, [w.name for w in self.walls])
        if status[L.S_CODE] != L.OK:
            self._raise_blowup(status, status_f)

    def _raise_blowup(self, status, status_f):
        code = int(status[L.S_CODE])
        pid = int(self._pid[status[L.S_INDEX]])
        step = int(status[L.S_STEP])
        when = f"at step {step} (t = {step * self.dt:.6g} s)"
        tc = self.collision_time
        advice = (
            f"reduce dt (now {self.dt:g} s = t_c/{tc / self.dt:.3g}) or raise E "
            f"(now {self.law.young_modulus:g} Pa), or check for grains pushed together (a wall moved onto them)"
        )
        ratio = float(status_f[0])
        key = int(status[L.S_PARTNER])
        if code != L.BLOWUP_NAN:
            other = f"grain {key}" if key >= 0 else f"wall {self.walls[-1 - key].name or -1 - key}"
        if code == L.BLOWUP_NAN:
            what = f"the run diverged: grain {pid} has a non-finite position, velocity or spin {when}"
        elif code == L.BLOWUP_THROUGH_WALL:
            what = (
                f"the run diverged: the centre of grain {pid} reached or crossed {other} {when} (overlap {ratio:.3g} r)"
            )
        elif code == L.BLOWUP_CENTRE_INSIDE:
            what = (
                f"the run diverged: grain {pid} and {other} overlap by {ratio:.3g} of the smaller radius, "
                f"a centre inside the other grain, {when}"
            )
        else:
            what = (
                f"grain {pid} overlaps {other} by {ratio:.3g} of the radius, beyond the limit "
                f"max_overlap = {self.options.max_overlap:g}, {when}"
            )
        raise SimulationError(f"{what}: {advice}")

    # ------------------------------------------------------------------ reading
    @property
    def n_particles(self) -> int:
        return int(self._pf.shape[1])

    @property
    def step_count(self) -> int:
        return int(self._state.counters[L.C_STEP])

    @property
    def time(self) -> float:
        return self.step_count * self.dt

    @property
    def rebuild_count(self) -> int:
        return int(self._state.counters[L.C_REBUILDS])

    @property
    def collision_time(self) -> float:
        """Shortest undamped collision time π sqrt(m_eff / k_n), for two of the smallest grains, s (inf: no grains)."""
        if self._pf.shape[1] == 0:
            return math.inf
        return self.law.collision_time(float(self._pf[L.R].min()), radius_stiffness=self.options.radius_stiffness)

    @property
    def positions(self) -> np.ndarray:
        xz = np.column_stack((self._pf[L.X], self._pf[L.Z]))
        if self.periodic_x is not None:
            lo, hi = self.periodic_x
            xz[:, 0] -= (hi - lo) * np.floor((xz[:, 0] - lo) / (hi - lo))
        return self._by_id(xz)

    @property
    def velocities(self) -> np.ndarray:
        a = self._accelerations()
        half = 0.5 * self.dt
        v = np.column_stack((self._pf[L.VX] + half * a[:, 0], self._pf[L.VZ] + half * a[:, 1]))
        return self._by_id(v)

    @property
    def spins(self) -> np.ndarray:
        a = self._accelerations()
        return self._by_id(self._pf[L.W] + 0.5 * self.dt * a[:, 2])

    @property
    def radii(self) -> np.ndarray:
        return self._by_id(self._pf[L.R].copy())

    @property
    def masses(self) -> np.ndarray:
        return self._by_id(self._pf[L.M].copy())

    def kinetic_energy(self) -> float:
        """Σ ½ m |v|² + ½ I ω², J (at the current step)."""
        m = self.masses
        inertia = 0.4 * m * self.radii**2
        v = self.velocities
        return float(0.5 * np.sum(m * np.sum(v * v, axis=1)) + 0.5 * np.sum(inertia * self.spins**2))

    def contacts(self) -> Contacts:
        """The contacts of the last force evaluation (see :class:`Contacts`)."""
        return Contacts(*contact_table(self._state, self._par))

    def contact_count(self) -> int:
        """len(contacts()), without building the table."""
        return int(contact_total(self._state))

    def elastic_energy(self) -> float:
        """Energy stored in the contact springs, Σ ½ k_n δ² + F_t² / (2 k_s), J."""
        c = self.contacts()
        if len(c) == 0:
            return 0.0
        r = self.radii
        if self.options.radius_stiffness:
            ri = r[c.i]
            rj = np.where(c.j >= 0, r[np.maximum(c.j, 0)], ri)
            kn = np.where(c.j >= 0, 2.0 * self.law.young_modulus * ri * rj / (ri + rj), self.law.young_modulus * ri)
        else:
            kn = np.full(len(c), self.law.normal_stiffness)
        ks = self.law.tangential_ratio * kn
        return float(np.sum(0.5 * kn * c.overlap**2 + c.tangential_force**2 / (2.0 * ks)))

    @property
    def largest_overlap(self) -> float:
        """The largest δ / r_min over the steps of the last run (no contact table needed)."""
        return float(self._worst)

    def overlap_stats(self, above: float = math.inf) -> tuple[float, float, int]:
        """(largest δ / r_min over the steps of the last run, 99th percentile of δ / r_min now,
        the contacts now with δ / r_min > ``above``); δ / r for a wall contact."""
        if not float(above) >= 0.0:
            raise InputError(f"above = {above} must be a fraction >= 0 of the smaller radius (inf: count none)")
        p99, count = overlap_summary(self._state, self._par, _PERCENTILE, float(above))
        return float(self._worst), float(p99), int(count)

    # ------------------------------------------------------------------ changing the scene
    def set_wall(self, k: int, point=None, direction=None, length=None, velocity=None) -> None:
        """Put wall k elsewhere (its normal, for a plane, is ``direction``) or give it a velocity (m/s).

        A velocity is kept, call after call, until set again; the wall's point advances by
        V dt every step and its contacts feel V (see :mod:`granjump.dem.walls`).
        """
        if not (0 <= int(k) < len(self.walls)):
            raise InputError(f"wall index {k} is outside [0, {len(self.walls) - 1}]")
        self.walls[k] = self.walls[k].moved(point=point, direction=direction, length=length, velocity=velocity)
        self._state = self._state._replace(walls=pack_walls(self.walls))

    def _clear_history(self, ids: np.ndarray):
        rows = self._rows()[ids]
        st = self._state
        st.wall_touching[rows] = 0
        st.wall_tangential_force[rows] = 0.0
        st.wall_normal_force[rows] = 0.0
        clear_pair_history(st, rows)

    def teleport(self, ids, positions, velocities=0.0, spins=0.0) -> None:
        """Put grains ``ids`` elsewhere, with new velocities and spins; their history is cleared."""
        ids = np.asarray(ids, dtype=np.int64).reshape(-1)
        if ids.size == 0:
            return
        if ids.min() < 0 or ids.max() >= self.n_particles or np.unique(ids).size != ids.size:
            raise InputError(f"teleport ids must be distinct and in [0, {self.n_particles - 1}]")
        k = ids.size
        xz = _as_xz(positions, k, "positions")
        vel = _as_xz(np.broadcast_to(np.asarray(velocities, dtype=np.float64), (k, 2)), k, "velocities")
        spin = np.broadcast_to(np.asarray(spins, dtype=np.float64), (k,)).copy()
        rows = self._rows()[ids]
        self._pf[L.X, rows], self._pf[L.Z, rows] = xz[:, 0], xz[:, 1]
        self._wrap_positions()
        self._check_wall_overlaps(rows)
        self._clear_history(ids)
        self._set_velocities(rows, vel, spin)
        self._state.counters[L.C_REBUILD] = 1

    def add_particles(self, positions, radii, velocities=None) -> np.ndarray:
        """Append grains (free, no spin); returns their new ids."""
        r = _radii(radii)
        k = r.size
        xz = _as_xz(positions, k, "positions")
        vel = np.zeros((k, 2)) if velocities is None else _as_xz(velocities, k, "velocities")
        n = self.n_particles
        rows = np.arange(n, n + k)
        before = self._state
        st = before
        width = st.slot_partner.shape[1]
        n_walls = st.walls.shape[0]
        self._state = st._replace(
            particle_fields=np.concatenate((st.particle_fields, np.zeros((L.N_FIELDS, k))), axis=1),
            particle_id=np.concatenate((st.particle_id, np.arange(n, n + k, dtype=np.int64))),
            slot_partner=np.concatenate((st.slot_partner, np.full((k, width), L.EMPTY, dtype=np.int64))),
            slot_tangential_force=np.concatenate((st.slot_tangential_force, np.zeros((k, width)))),
            slot_normal_force=np.concatenate((st.slot_normal_force, np.zeros((k, width)))),
            slot_count=np.concatenate((st.slot_count, np.zeros(k, dtype=np.int64))),
            wall_tangential_force=np.concatenate((st.wall_tangential_force, np.zeros((k, n_walls)))),
            wall_normal_force=np.concatenate((st.wall_normal_force, np.zeros((k, n_walls)))),
            wall_touching=np.concatenate((st.wall_touching, np.zeros((k, n_walls), dtype=np.int8))),
        )
        pf = self._pf
        pf[L.X, rows], pf[L.Z, rows] = xz[:, 0], xz[:, 1]
        self._set_radii_masses(rows, r)
        pf[L.FREEX, rows] = pf[L.FREEZ, rows] = pf[L.FREEW, rows] = 1.0
        try:
            self._check_scale()
            self._wrap_positions()
            self._check_wall_overlaps(rows)
        except InputError:
            self._state = before
            raise
        self._set_velocities(rows, vel, np.zeros(k))
        self._state.counters[L.C_REBUILD] = 1
        return np.arange(n, n + k, dtype=np.int64)

    # ------------------------------------------------------------------ state
    #: version of get_state()'s layout; a state of another version is refused by from_state
    STATE_LAYOUT = 3

    def get_state(self) -> dict:
        """Copies of everything needed to resume bit-identically (with the same law, walls, dt...)."""
        state = {name: np.array(value, copy=True) for name, value in self._state._asdict().items()}
        state["worst"] = float(self._worst)
        state["layout"] = self.STATE_LAYOUT
        return state

    @classmethod
    def from_state(
        cls,
        state: dict,
        *,
        law: ContactLaw,
        walls=(),
        gravity=(0.0, -9.81),
        dt: float = 3e-4,
        periodic_x=None,
        options: EngineOptions = EngineOptions(),
    ) -> Simulation:
        """Rebuild a Simulation from ``get_state()`` and the set-up it was made with.

        The walls' positions and velocities come from the state (walls move during a run);
        ``walls`` must be the same walls (their number and kinds are checked, their names kept).
        """
        if state.get("layout") != cls.STATE_LAYOUT:
            raise InputError(
                f"the engine state has layout {state.get('layout')!r}; this engine reads layout {cls.STATE_LAYOUT}"
            )
        sim = cls.__new__(cls)
        given = sim._setup(law, walls, gravity, dt, periodic_x, options)
        arrays = {name: np.array(state[name], copy=True) for name in EngineState._fields}
        saved = arrays["walls"]
        if saved.shape[0] != given.shape[0]:
            raise InputError(f"the state has {saved.shape[0]} walls; {given.shape[0]} were given")
        if not np.array_equal(saved[:, W_KIND], given[:, W_KIND]):
            raise InputError("the walls given are not of the kinds (plane or segment) the state was made with")
        sim.walls = unpack_walls(saved, [w.name for w in sim.walls])
        sim._state = EngineState(**arrays)
        sim._worst = float(state["worst"])
        sim._check_scale()
        return sim
