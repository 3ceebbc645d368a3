"""Time sums of the coarse-grained fields over samples, and their means under sim.nc's names."""

import numpy as np

from granjump.errors import InputError
from granjump.fields.grid import FieldGrid
from granjump.fields.kernels import deposit_bed_forces, deposit_contacts, deposit_discs

# The names of sim.nc's time-averaged fields: on the (z, x) grid, and along x.
FIELDS_ZX = (
    "area_fraction",
    "mass_density",
    "velocity_x",
    "velocity_z",
    "velocity_xx",
    "velocity_zz",
    "velocity_xz",
    "granular_temperature",
    "stress_kinetic_xx",
    "stress_kinetic_zz",
    "stress_kinetic_xz",
    "stress_contact_xx",
    "stress_contact_zz",
    "stress_contact_xz",
    "stress_xx",
    "stress_zz",
    "stress_xz",
)
FIELDS_X = ("mass_flux_x", "basal_normal_stress", "basal_shear_stress")

# Per-cell (nz, nx) sums, in the order they are kept in a state.
_CELL_SUMS = (
    "area_sum",  # Σ_samples Σ_p a_pC                        m²
    "mass_sum",  # Σ w_pC,  w_pC = m_p a_pC / (π r_p²)          kg
    "momentum_x_sum",  # Σ w_pC u_x                                 kg m s⁻¹
    "momentum_z_sum",  # Σ w_pC u_z
    "momentum_xx_sum",  # Σ w_pC u_x u_x                             kg m² s⁻²
    "momentum_zz_sum",  # Σ w_pC u_z u_z
    "momentum_xz_sum",  # Σ w_pC u_x u_z
    "contact_xx_sum",  # Σ_c −F_x b_x λ_cC/|b|                      N m
    "contact_zz_sum",  # Σ_c −F_z b_z λ_cC/|b|
    "contact_xz_sum",  # Σ_c −F_x b_z λ_cC/|b|
)
# Per-column (nx,) sums of the forces on the bed.
_COLUMN_SUMS = (
    "bed_normal_sum",  # Σ F_z over bed contacts in the column      N
    "bed_shear_sum",  # Σ −F_x                                     N
)


def _float_array(value, name, shape):
    """``value`` as a C-contiguous float64 array of ``shape`` (−1 = any length), all finite."""
    array = np.ascontiguousarray(value, dtype=np.float64)
    if array.ndim != len(shape) or any(want not in (-1, got) for want, got in zip(shape, array.shape, strict=True)):
        raise InputError(f"{name} must have shape {shape} (−1: any), got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise InputError(f"{name} has non-finite entries")
    return array


class FieldAccumulator:
    """Accumulates samples of the grains and their contacts on a ``FieldGrid``.

    ``add_sample`` cuts each disc exactly into the cells and spreads each contact's virial
    along its branch (see ``granjump.fields`` for the kernel); ``mean`` turns the time sums
    into the fields of sim.nc. ``bed_wall`` is the engine's wall index of the bed (z = 0,
    along x): its contacts give the basal stresses.
    """

    def __init__(self, grid, bed_wall):
        if not isinstance(grid, FieldGrid):
            raise InputError(f"grid must be a FieldGrid, got {type(grid).__name__}")
        if int(bed_wall) != bed_wall or bed_wall < 0:
            raise InputError(f"bed_wall = {bed_wall} must be a wall index ≥ 0")
        self.grid = grid
        self.bed_wall = int(bed_wall)
        self.n_samples = 0
        nz, nx = grid.shape
        self._sums = {name: np.zeros((nz, nx)) for name in _CELL_SUMS}
        self._sums.update({name: np.zeros(nx) for name in _COLUMN_SUMS})

    def add_sample(
        self,
        positions,
        velocities,
        radii,
        masses,
        contact_i,
        contact_wall,
        normal,
        normal_force,
        tangential_force,
        branch,
    ):
        """Add one snapshot.

        Grains: positions (N, 2) m, velocities (N, 2) m s⁻¹, radii (N,) m > 0, masses (N,) kg > 0.
        Contacts (n of them, the engine's ``Contacts`` arrays): contact_i (n,) grain index,
        contact_wall (n,) wall index or −1, normal (n, 2) unit vector from i towards j or the
        wall, normal_force (n,) N, tangential_force (n,) N along (−n_z, n_x), branch (n, 2) m
        from i's centre to j's centre (minimum image) or to the wall contact point.
        """
        positions = _float_array(positions, "positions", (-1, 2))
        n_grains = positions.shape[0]
        velocities = _float_array(velocities, "velocities", (n_grains, 2))
        radii = _float_array(radii, "radii", (n_grains,))
        masses = _float_array(masses, "masses", (n_grains,))
        if np.any(radii <= 0.0) or np.any(masses <= 0.0):
            raise InputError("radii and masses must all be positive")
        contact_i = np.ascontiguousarray(contact_i, dtype=np.int64)
        n_contacts = contact_i.shape[0]
        if contact_i.ndim != 1 or np.any(contact_i < 0) or np.any(contact_i >= n_grains):
            raise InputError(f"contact_i must be grain indices in [0, {n_grains}), one per contact")
        contact_wall = np.ascontiguousarray(contact_wall, dtype=np.int64)
        if contact_wall.shape != (n_contacts,):
            raise InputError(f"contact_wall must have shape ({n_contacts},), got {contact_wall.shape}")
        normal = _float_array(normal, "normal", (n_contacts, 2))
        normal_force = _float_array(normal_force, "normal_force", (n_contacts,))
        tangential_force = _float_array(tangential_force, "tangential_force", (n_contacts,))
        branch = _float_array(branch, "branch", (n_contacts, 2))

        grid = self.grid
        s = self._sums
        deposit_discs(
            positions,
            velocities,
            radii,
            masses,
            grid.x_edges,
            grid.z_edges,
            grid.period,
            s["area_sum"],
            s["mass_sum"],
            s["momentum_x_sum"],
            s["momentum_z_sum"],
            s["momentum_xx_sum"],
            s["momentum_zz_sum"],
            s["momentum_xz_sum"],
            True,
        )
        deposit_contacts(
            positions,
            contact_i,
            normal,
            normal_force,
            tangential_force,
            branch,
            grid.x_edges,
            grid.z_edges,
            grid.period,
            s["contact_xx_sum"],
            s["contact_zz_sum"],
            s["contact_xz_sum"],
        )
        deposit_bed_forces(
            positions,
            contact_i,
            contact_wall,
            normal,
            normal_force,
            tangential_force,
            branch,
            self.bed_wall,
            grid.x_edges,
            grid.period,
            s["bed_normal_sum"],
            s["bed_shear_sum"],
        )
        self.n_samples += 1

    def mean(self):
        """The time-averaged fields, named as in sim.nc, as a dict of numpy arrays.

        With S samples, cell area A and per-cell sums as in ``_CELL_SUMS``:
        area_fraction = Σa/(S A); mass_density ρ = Σw/(S A) (kg m⁻²);
        velocity_α = Σw u_α / Σw; velocity_αβ = Σw u_α u_β / Σw (NaN where Σw = 0);
        covariance C_αβ = velocity_αβ − velocity_α velocity_β, computed as
        (Σw u_α u_β − Σw u_α Σw u_β / Σw)/Σw (it holds temporal as well as spatial fluctuations);
        granular_temperature = ½ (C_xx + C_zz); stress_kinetic_αβ = ρ C_αβ, 0 where Σw = 0;
        stress_contact_αβ = Σ virial/(S A) (N m⁻¹); stress_αβ = kinetic + contact;
        mass_flux_x (nx,) = Σ_z (Σw u_x)/(S A) dz (kg s⁻¹); basal_normal_stress and
        basal_shear_stress (nx,) = column force sums/(S dx) (N m⁻¹). ``field_samples`` = S.
        With no samples every field is NaN.
        """
        grid = self.grid
        s = self._sums
        n_samples = self.n_samples
        if n_samples == 0:
            nz, nx = grid.shape
            fields = {name: np.full((nz, nx), np.nan) for name in FIELDS_ZX}
            fields.update({name: np.full(nx, np.nan) for name in FIELDS_X})
            fields["field_samples"] = 0
            return fields
        sample_area = n_samples * grid.cell_area
        mass = s["mass_sum"]
        occupied = mass > 0.0
        safe_mass = np.where(occupied, mass, 1.0)

        def mass_weighted(total):
            return np.where(occupied, total / safe_mass, np.nan)

        density = mass / sample_area
        covariance = {
            "xx": mass_weighted(s["momentum_xx_sum"] - s["momentum_x_sum"] ** 2 / safe_mass),
            "zz": mass_weighted(s["momentum_zz_sum"] - s["momentum_z_sum"] ** 2 / safe_mass),
            "xz": mass_weighted(s["momentum_xz_sum"] - s["momentum_x_sum"] * s["momentum_z_sum"] / safe_mass),
        }
        fields = {
            "area_fraction": s["area_sum"] / sample_area,
            "mass_density": density,
            "velocity_x": mass_weighted(s["momentum_x_sum"]),
            "velocity_z": mass_weighted(s["momentum_z_sum"]),
            "velocity_xx": mass_weighted(s["momentum_xx_sum"]),
            "velocity_zz": mass_weighted(s["momentum_zz_sum"]),
            "velocity_xz": mass_weighted(s["momentum_xz_sum"]),
            "granular_temperature": 0.5 * (covariance["xx"] + covariance["zz"]),
        }
        for component in ("xx", "zz", "xz"):
            kinetic = np.where(occupied, density * covariance[component], 0.0)
            contact = s[f"contact_{component}_sum"] / sample_area
            fields[f"stress_kinetic_{component}"] = kinetic
            fields[f"stress_contact_{component}"] = contact
            fields[f"stress_{component}"] = kinetic + contact
        fields["mass_flux_x"] = (s["momentum_x_sum"] / sample_area * grid.dz[:, None]).sum(axis=0)
        fields["basal_normal_stress"] = s["bed_normal_sum"] / (n_samples * grid.dx)
        fields["basal_shear_stress"] = s["bed_shear_sum"] / (n_samples * grid.dx)
        fields["field_samples"] = n_samples
        return fields

    def get_state(self):
        """Everything needed to resume bit-identically: plain numpy arrays and scalars."""
        state = {
            "x_edges": self.grid.x_edges.copy(),
            "z_edges": self.grid.z_edges.copy(),
            "periodic_x": int(self.grid.periodic_x),
            "bed_wall": self.bed_wall,
            "n_samples": self.n_samples,
        }
        state.update({name: array.copy() for name, array in self._sums.items()})
        return state

    @classmethod
    def from_state(cls, state):
        """Rebuild an accumulator from ``get_state()``'s dict (arrays copied, shapes checked)."""
        missing = {"x_edges", "z_edges", "periodic_x", "bed_wall", "n_samples", *_CELL_SUMS, *_COLUMN_SUMS} - set(state)
        if missing:
            raise InputError(f"field accumulator state lacks {sorted(missing)}")
        grid = FieldGrid(state["x_edges"], state["z_edges"], bool(state["periodic_x"]))
        accumulator = cls(grid, int(state["bed_wall"]))
        n_samples = int(state["n_samples"])
        if n_samples < 0:
            raise InputError(f"field accumulator state has n_samples = {n_samples} < 0")
        accumulator.n_samples = n_samples
        for name, array in accumulator._sums.items():
            value = np.array(state[name], dtype=np.float64)
            if value.shape != array.shape:
                raise InputError(
                    f"field accumulator state {name} has shape {value.shape}, the grid needs {array.shape}"
                )
            array[...] = value
        return accumulator


# Per-cell sums kept for each time block (deposit_discs without the higher moments, whose
# arrays it then leaves alone).
_BLOCK_SUMS = ("area_sum", "mass_sum", "momentum_x_sum")
_UNUSED = np.zeros((0, 0))
#: the block fields of sim.nc: dimensions (block, z_block, x_block)
FIELDS_BLOCK = ("block_area_fraction", "block_mass_density", "block_momentum_x")


class BlockAccumulator:
    """Time-block sums of the area, mass and x-momentum of the grains on a grid of their own.

    The measuring phase is cut into ``n_blocks`` consecutive blocks of samples; ``add_sample``
    adds a snapshot to its block (exact disc cross-sections, as ``FieldAccumulator``). The
    block means give the time-averaged mass flux ρu = Σw u_x/(S A) of each block, from which
    the analysis builds the mass-flux streamfunction and its uncertainty (the spread of the
    blocks). Only these three sums are kept per block, so a fine grid (cells of about d)
    stays small.
    """

    def __init__(self, grid, n_blocks):
        if not isinstance(grid, FieldGrid):
            raise InputError(f"grid must be a FieldGrid, got {type(grid).__name__}")
        if isinstance(n_blocks, bool) or int(n_blocks) != n_blocks or n_blocks < 1:
            raise InputError(f"n_blocks = {n_blocks} must be an integer >= 1")
        self.grid = grid
        self.n_blocks = int(n_blocks)
        nz, nx = grid.shape
        self.samples = np.zeros(self.n_blocks, dtype=np.int64)
        self._sums = {name: np.zeros((self.n_blocks, nz, nx)) for name in _BLOCK_SUMS}

    def add_sample(self, positions, velocities, radii, masses, block):
        """Add one snapshot of the grains (shapes as ``FieldAccumulator.add_sample``) to ``block``."""
        if isinstance(block, bool) or int(block) != block or not 0 <= block < self.n_blocks:
            raise InputError(f"block = {block} must be an integer in [0, {self.n_blocks})")
        positions = _float_array(positions, "positions", (-1, 2))
        n_grains = positions.shape[0]
        velocities = _float_array(velocities, "velocities", (n_grains, 2))
        radii = _float_array(radii, "radii", (n_grains,))
        masses = _float_array(masses, "masses", (n_grains,))
        if np.any(radii <= 0.0) or np.any(masses <= 0.0):
            raise InputError("radii and masses must all be positive")
        block = int(block)
        s, grid = self._sums, self.grid
        deposit_discs(
            positions,
            velocities,
            radii,
            masses,
            grid.x_edges,
            grid.z_edges,
            grid.period,
            s["area_sum"][block],
            s["mass_sum"][block],
            s["momentum_x_sum"][block],
            *(_UNUSED,) * 4,
            False,
        )
        self.samples[block] += 1

    def means(self):
        """The block means as a dict of numpy arrays, named as in sim.nc.

        ``block_area_fraction`` = Σa/(S_b A), ``block_mass_density`` = Σw/(S_b A) (kg m⁻²) and
        ``block_momentum_x`` = Σw u_x/(S_b A) (kg m⁻¹ s⁻¹), each (block, z, x) with S_b the
        block's samples (NaN for a block without samples); ``block_samples`` (block,).
        """
        count = self.samples[:, None, None] * self.grid.cell_area[None, :, :]
        safe = np.where(count > 0, count, 1.0)
        means = {
            field: np.where(count > 0, self._sums[name] / safe, np.nan)
            for field, name in zip(FIELDS_BLOCK, _BLOCK_SUMS, strict=True)
        }
        means["block_samples"] = self.samples.copy()
        return means

    def get_state(self):
        """Everything needed to resume bit-identically: plain numpy arrays and scalars."""
        state = {
            "x_edges": self.grid.x_edges.copy(),
            "z_edges": self.grid.z_edges.copy(),
            "n_blocks": self.n_blocks,
            "samples": self.samples.copy(),
        }
        state.update({name: array.copy() for name, array in self._sums.items()})
        return state

    @classmethod
    def from_state(cls, state):
        """Rebuild a block accumulator from ``get_state()``'s dict (arrays copied, shapes checked)."""
        missing = {"x_edges", "z_edges", "n_blocks", "samples", *_BLOCK_SUMS} - set(state)
        if missing:
            raise InputError(f"block accumulator state lacks {sorted(missing)}")
        blocks = cls(FieldGrid(state["x_edges"], state["z_edges"]), int(state["n_blocks"]))
        samples = np.array(state["samples"], dtype=np.int64)
        if samples.shape != blocks.samples.shape or np.any(samples < 0):
            raise InputError(f"block accumulator state has samples {samples}, the blocks need {blocks.n_blocks}")
        blocks.samples[:] = samples
        for name, array in blocks._sums.items():
            value = np.array(state[name], dtype=np.float64)
            if value.shape != array.shape:
                raise InputError(
                    f"block accumulator state {name} has shape {value.shape}, the grid needs {array.shape}"
                )
            array[...] = value
        return blocks
