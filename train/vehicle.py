"""Lei & Noda 2D half-vehicle (10 DOF) and trains of such cars.

One 2D model runs on each rail, with half masses and inertias (seed 003 §2.2, Table 6). Vertical
displacements are positive downward (the direction of the wheel load), docs/design.md §2; the displacement of a
rigid body at longitudinal position x is z + x φ, with x positive towards the front of the car (the direction
of travel). docs/theory.md §5 gives the assembly implemented here.

Degrees of freedom, in this order (``Vehicle.DOF_NAMES``)::

    0 z_c    car-body bounce [m]          1 phi_c   car-body pitch [rad]
    2 z_b1   leading-bogie bounce [m]     3 phi_b1  leading-bogie pitch [rad]
    4 z_b2   trailing-bogie bounce [m]    5 phi_b2  trailing-bogie pitch [rad]
    6..9 z_w1..z_w4  wheels, front to back [m]

Wheel (axle) j sits at car-local x_wj: +L_c+L_t, +L_c-L_t, -L_c+L_t, -L_c-L_t with L_c = bogie_spacing/2,
L_t = wheelbase/2. The wheel order is the axle order of :class:`Train`.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg

from pip_tunnel import checks as chk
from pip_tunnel.config import njit

N_DOF = 10
N_WHEELS = 4
_WHEEL_SLICE = slice(N_DOF - N_WHEELS, N_DOF)


@njit
def _dynamic_matrix(w, mass, damping, stiffness, dyn):
    """dyn = K + iωC − ω²M (the vehicle's dynamic stiffness at one ω)."""
    d = mass.shape[0]
    for a in range(d):
        for b in range(d):
            dyn[a, b] = stiffness[a, b] - w * w * mass[a, b] + 1j * w * damping[a, b]


@njit
def _wheel_receptance_kernel(omega, mass, damping, stiffness, out):
    """out[i] = [(K + iω_i C − ω_i² M)^{-1}]_ww for the last ``out.shape[1]`` DOFs (the wheels).

    omega (n,) float; mass, damping, stiffness (d, d) float; out (n, nw, nw) complex, written in place.
    """
    d = mass.shape[0]
    nw = out.shape[1]
    rhs = np.zeros((d, nw), dtype=np.complex128)
    for j in range(nw):
        rhs[d - nw + j, j] = 1.0
    dyn = np.empty((d, d), dtype=np.complex128)
    for i in range(omega.shape[0]):
        _dynamic_matrix(omega[i], mass, damping, stiffness, dyn)
        x = np.linalg.solve(dyn, rhs)
        for a in range(nw):
            for b in range(nw):
                out[i, a, b] = x[d - nw + a, b]


@njit
def _wheel_impedance_kernel(omega, mass, damping, stiffness, out):
    """out[i] = D_ww − D_wi D_ii^{-1} D_iw with D = K + iω_i C − ω_i² M: the dynamic stiffness condensed
    onto the last ``out.shape[1]`` DOFs (the wheels); finite at ω = 0, where the receptance is not.
    """
    d = mass.shape[0]
    nw = out.shape[1]
    ni = d - nw
    dyn = np.empty((d, d), dtype=np.complex128)
    for i in range(omega.shape[0]):
        _dynamic_matrix(omega[i], mass, damping, stiffness, dyn)
        dii = np.ascontiguousarray(dyn[:ni, :ni])
        diw = np.ascontiguousarray(dyn[:ni, ni:])
        y = np.linalg.solve(dii, diw)
        for a in range(nw):
            for b in range(nw):
                s = dyn[ni + a, ni + b]
                for c in range(ni):
                    s -= dyn[ni + a, c] * y[c, b]
                out[i, a, b] = s


def _omega_array(omega) -> np.ndarray:
    return chk.finite_array("omega", omega, dtype=float)


@dataclass(frozen=True)
class Vehicle:
    """Lei & Noda 2D half-vehicle on one rail: car body, two bogies, four wheels (10 DOF).

    All masses and inertias are the halves carried by one rail (seed 003 §5.1).

    Parameters
    ----------
    wheel_mass : float
        m_w, wheel plus half axle [kg], > 0.
    bogie_mass : float
        m_bog, half bogie [kg], > 0.
    bogie_inertia : float
        J_bog, pitch inertia of a half bogie [kg m²], > 0.
    body_mass : float
        m_c, half car body [kg], > 0.
    body_inertia : float
        J_c, pitch inertia of a half car body [kg m²], > 0.
    primary_stiffness : float
        k_ps, one primary spring (per wheel) [N/m], ≥ 0.
    primary_damping : float
        c_ps, one primary dashpot (per wheel) [N s/m], ≥ 0.
    secondary_stiffness : float
        k_ss, one secondary spring (per bogie) [N/m], ≥ 0.
    secondary_damping : float
        c_ss, one secondary dashpot (per bogie) [N s/m], ≥ 0.
    contact_stiffness : float
        k_H, linearised Hertz spring of one wheel/rail contact [N/m], > 0 (seed Eq. 6 divides by it).
    wheelbase : float
        Distance between the two axles of a bogie, 2 L_t [m], > 0.
    bogie_spacing : float
        Distance between the two bogie centres of the car, 2 L_c [m], > wheelbase.

    References
    ----------
    Lei & Noda, JSV 258 (2002) 147-165 [L]; seed 003 §2.2 and Table 6; docs/theory.md §5.
    """

    wheel_mass: float
    bogie_mass: float
    bogie_inertia: float
    body_mass: float
    body_inertia: float
    primary_stiffness: float
    primary_damping: float
    secondary_stiffness: float
    secondary_damping: float
    contact_stiffness: float
    wheelbase: float
    bogie_spacing: float

    DOF_NAMES = ("z_c", "phi_c", "z_b1", "phi_b1", "z_b2", "phi_b2", "z_w1", "z_w2", "z_w3", "z_w4")

    def __post_init__(self):
        units = {
            "wheel_mass": "kg",
            "bogie_mass": "kg",
            "bogie_inertia": "kg m^2",
            "body_mass": "kg",
            "body_inertia": "kg m^2",
            "contact_stiffness": "N/m",
            "wheelbase": "m",
            "bogie_spacing": "m",
        }
        for f, u in units.items():
            object.__setattr__(self, f, chk.positive(f"Vehicle.{f}", getattr(self, f), u))
        for f, u in (
            ("primary_stiffness", "N/m"),
            ("primary_damping", "N s/m"),
            ("secondary_stiffness", "N/m"),
            ("secondary_damping", "N s/m"),
        ):
            object.__setattr__(self, f, chk.nonnegative(f"Vehicle.{f}", getattr(self, f), u))
        if not self.bogie_spacing > self.wheelbase:
            raise ValueError(
                f"Vehicle.bogie_spacing must be > Vehicle.wheelbase = {self.wheelbase!r} m (the axles of the two "
                f"bogies would overlap), got {self.bogie_spacing!r}"
            )

    @classmethod
    def preset(cls, name: str = "seed003") -> "Vehicle":
        """Named parameter sets. ``"seed003"``: seed 003 Table 6 and §5.1 (2.2 m wheelbase, 15 m bogie centres)."""
        chk.one_of("Vehicle.preset name", name, ("seed003",))
        return cls(
            wheel_mass=950.0,
            bogie_mass=4700.0,
            bogie_inertia=1300.0,
            body_mass=22500.0,
            body_inertia=5.5e5,
            primary_stiffness=1.4e6,
            primary_damping=9.0e3,
            secondary_stiffness=6.0e5,
            secondary_damping=2.1e4,
            contact_stiffness=1.0e9,
            wheelbase=2.2,
            bogie_spacing=15.0,
        )

    def with_contact_stiffness(self, contact_stiffness: float) -> "Vehicle":
        """A copy with another Hertz stiffness k_H [N/m]."""
        return replace(self, contact_stiffness=contact_stiffness)

    # ---- geometry ---------------------------------------------------------------------------------
    @property
    def bogie_positions(self) -> np.ndarray:
        """Car-local x of the bogie centres (+L_c, −L_c) [m], shape (2,)."""
        lc = 0.5 * self.bogie_spacing
        return np.array([lc, -lc])

    @property
    def axle_offsets(self) -> np.ndarray:
        """Car-local x of the four axles, front to back, measured from the car centre [m], shape (4,)."""
        lt = 0.5 * self.wheelbase
        xb = self.bogie_positions
        return np.array([xb[0] + lt, xb[0] - lt, xb[1] + lt, xb[1] - lt])

    @property
    def total_mass(self) -> float:
        """M_tot = m_c + 2 m_bog + 4 m_w [kg] (one rail)."""
        return self.body_mass + 2.0 * self.bogie_mass + 4.0 * self.wheel_mass

    def static_wheel_loads(self, gravity: float = 9.81) -> np.ndarray:
        """Static load of each wheel on its rail [N], shape (4,), positive down.

        The body weight splits equally between the bogies (they are symmetric about the car centre) and each
        bogie's share equally between its two wheels.
        """
        g = chk.positive("gravity", gravity, "m/s^2")
        per_wheel = (0.25 * self.body_mass + 0.5 * self.bogie_mass + self.wheel_mass) * g
        return np.full(N_WHEELS, per_wheel)

    # ---- matrices ---------------------------------------------------------------------------------
    def _connection_vectors(self) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Elongation vectors a (δ = aᵀq) of the two secondary and four primary suspensions (docs/theory.md §5)."""
        xb = self.bogie_positions
        xw = self.axle_offsets
        secondary, primary = [], []
        for i in range(2):
            a = np.zeros(N_DOF)
            a[0], a[1], a[2 + 2 * i] = 1.0, xb[i], -1.0
            secondary.append(a)
            for j in (2 * i, 2 * i + 1):
                a = np.zeros(N_DOF)
                a[2 + 2 * i], a[3 + 2 * i], a[6 + j] = 1.0, xw[j] - xb[i], -1.0
                primary.append(a)
        return secondary, primary

    def _assemble(self, k_secondary: float, k_primary: float) -> np.ndarray:
        secondary, primary = self._connection_vectors()
        mat = np.zeros((N_DOF, N_DOF))
        for a in secondary:
            mat += k_secondary * np.outer(a, a)
        for a in primary:
            mat += k_primary * np.outer(a, a)
        return mat

    @property
    def mass_matrix(self) -> np.ndarray:
        """M = diag(m_c, J_c, m_bog, J_bog, m_bog, J_bog, m_w ×4) [kg, kg m²], shape (10, 10)."""
        return np.diag(
            [self.body_mass, self.body_inertia]
            + [self.bogie_mass, self.bogie_inertia] * 2
            + [self.wheel_mass] * N_WHEELS
        )

    @property
    def stiffness_matrix(self) -> np.ndarray:
        """Suspension stiffness K [N/m, N, N m] (no Hertz springs), shape (10, 10); 4 zero-energy modes."""
        return self._assemble(self.secondary_stiffness, self.primary_stiffness)

    @property
    def damping_matrix(self) -> np.ndarray:
        """Viscous suspension damping C, same pattern as K [N s/m, ...], shape (10, 10)."""
        return self._assemble(self.secondary_damping, self.primary_damping)

    # ---- frequency response ----------------------------------------------------------------------
    def receptance(self, omega) -> np.ndarray:
        """Receptance of the free vehicle at its four wheels (rails not attached, no Hertz springs).

        H_v(ω̃) = [(K + iω̃C − ω̃²M)^{-1}]_ww; entry (j, l) is the downward displacement of wheel j per unit
        downward force on wheel l. The vehicle moves with the frame, so ω̃ is used without Doppler shift.
        H_v(−ω̃) = conj H_v(ω̃).

        Parameters
        ----------
        omega : array_like(float)
            Moving-frame angular frequency ω̃ [rad/s], any shape, nonzero.

        Returns
        -------
        ndarray(complex), shape ``omega.shape + (4, 4)``
            Receptance [m/N], symmetric.

        Raises
        ------
        ValueError
            If any ω̃ = 0: the vehicle is free-floating (4 rigid-body modes) and its receptance is unbounded.
            Use :meth:`wheel_impedance`, which is finite there (it vanishes at ω̃ = 0).

        References
        ----------
        Seed 003 Eqs. 2-3; docs/theory.md §5.
        """
        w = _omega_array(omega)
        if np.any(w == 0.0):
            raise ValueError(
                "omega must be nonzero for Vehicle.receptance: the free vehicle has 4 rigid-body modes and an "
                "unbounded receptance at omega = 0; use Vehicle.wheel_impedance (finite, zero at omega = 0)"
            )
        self._warn_low_frequency(w)
        out = np.empty((w.size, N_WHEELS, N_WHEELS), dtype=np.complex128)
        self._run(_wheel_receptance_kernel, w.ravel(), out, "receptance")
        return out.reshape(w.shape + (N_WHEELS, N_WHEELS))

    def _run(self, kernel, w, out, what):
        """Call a wheel kernel; a singular dynamic stiffness (numba's LinAlgError) becomes a ValueError that names
        the frequency and the reason."""
        m, c, k = self.mass_matrix, self.damping_matrix, self.stiffness_matrix
        try:
            kernel(w, m, c, k, out)
            return
        except np.linalg.LinAlgError:
            pass
        for i in range(w.size):
            try:
                kernel(w[i:i + 1], m, c, k, out[i:i + 1])
            except np.linalg.LinAlgError:
                undamped = self.primary_damping == 0.0 and self.secondary_damping == 0.0
                part = "the undamped vehicle" if undamped else "an undamped part of the vehicle"
                held = " with the wheels held" if what == "wheel_impedance" else ""
                raise ValueError(
                    f"Vehicle.{what}: K + iωC − ω²M is singular at omega = {w[i]:.12g} rad/s "
                    f"({w[i] / (2 * math.pi):.12g} Hz): a natural frequency of {part}{held}, where the response "
                    "is unbounded (add primary/secondary damping or avoid this frequency)"
                ) from None

    def wheel_impedance(self, omega) -> np.ndarray:
        """Dynamic stiffness of the free vehicle condensed onto its wheels, Z_v = H_v^{-1} [N/m].

        Finite for every ω̃; Z_v(0) = 0 (the 4 rigid-body modes span the 4 wheel DOFs). Use it when the
        ω̃ grid contains 0: F = (I + Z_v A)^{-1} Z_v E_r with A = H_r + k_H^{-1} I equals seed Eq. 7.

        Parameters
        ----------
        omega : array_like(float)
            Moving-frame angular frequency ω̃ [rad/s], any shape.

        Returns
        -------
        ndarray(complex), shape ``omega.shape + (4, 4)``
            Z_v [N/m], symmetric.
        """
        w = _omega_array(omega)
        if self.primary_stiffness == 0.0 or self.secondary_stiffness == 0.0:
            if np.any(w == 0.0):
                raise ValueError(
                    "omega = 0 needs Vehicle.primary_stiffness > 0 and Vehicle.secondary_stiffness > 0 "
                    "(otherwise the bogies or the car body float freely when the wheels are held)"
                )
        out = np.empty((w.size, N_WHEELS, N_WHEELS), dtype=np.complex128)
        self._run(_wheel_impedance_kernel, w.ravel(), out, "wheel_impedance")
        return out.reshape(w.shape + (N_WHEELS, N_WHEELS))

    def _warn_low_frequency(self, w: np.ndarray) -> None:
        # cond(K − ω²M) ~ k/(ω² m); past ~1e10 the 10×10 solve loses more than 6 digits.
        wmin = float(np.min(np.abs(w)))
        kmax = max(self.primary_stiffness, self.secondary_stiffness, 1.0)
        if wmin**2 * self.wheel_mass < 1e-10 * kmax:
            warnings.warn(
                f"Vehicle.receptance at |omega| = {wmin:.3g} rad/s is ill-conditioned (free rigid-body modes); "
                "use Vehicle.wheel_impedance near omega = 0",
                stacklevel=3,
            )

    def natural_frequencies(self, contact_stiffness: float | None = None) -> np.ndarray:
        """Undamped natural frequencies on rigid rails, each wheel held by a Hertz spring [Hz].

        Parameters
        ----------
        contact_stiffness : float, optional
            k_H [N/m], > 0; defaults to ``self.contact_stiffness``.

        Returns
        -------
        ndarray(float), shape (10,)
            Ascending. For the seed vehicle: 1.047, 1.573, 4.308, 4.352, 8.119 (×2), 163.40 (×4) Hz
            (docs/theory.md §5).
        """
        kh = self.contact_stiffness if contact_stiffness is None else contact_stiffness
        kh = chk.positive("contact_stiffness", kh, "N/m")
        k = self.stiffness_matrix
        k[_WHEEL_SLICE, _WHEEL_SLICE] += kh * np.eye(N_WHEELS)
        lam = scipy.linalg.eigh(k, self.mass_matrix, eigvals_only=True)
        return np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * math.pi)


@dataclass(frozen=True)
class Train:
    """A train of cars, each a :class:`Vehicle` on one rail.

    Moving-frame convention: x̃ = x − v t is positive in the direction of travel; the first (leading) axle
    is at x̃ = 0 and every other axle at negative x̃. A trailing axle at x̃_n < 0 passes a fixed point
    −x̃_n / v seconds after the leading one.

    Parameters
    ----------
    cars : tuple of Vehicle
        The cars, front to back; at least one.
    car_gap : float
        Distance between the trailing bogie centre of a car and the leading bogie centre of the next [m],
        > 0 (7 m in seed 003 §5.1). It must exceed half the sum of the two wheelbases (no overlapping axles).

    References
    ----------
    Seed 003 §5.1 and Fig. 6.
    """

    cars: tuple
    car_gap: float = 7.0

    def __post_init__(self):
        cars = tuple(self.cars) if not isinstance(self.cars, Vehicle) else (self.cars,)
        if len(cars) == 0:
            raise ValueError("Train.cars must hold at least one Vehicle, got an empty sequence")
        for i, c in enumerate(cars):
            if not isinstance(c, Vehicle):
                raise ValueError(f"Train.cars[{i}] must be a Vehicle, got {type(c).__name__}")
        object.__setattr__(self, "cars", cars)
        object.__setattr__(self, "car_gap", chk.positive("Train.car_gap", self.car_gap, "m"))
        for a, b in zip(cars[:-1], cars[1:]):
            need = 0.5 * (a.wheelbase + b.wheelbase)
            if not self.car_gap > need:
                raise ValueError(
                    f"Train.car_gap must be > {need!r} m (half the sum of adjacent wheelbases), got {self.car_gap!r}"
                )

    @classmethod
    def preset(cls, name: str = "seed003") -> "Train":
        """``"seed003"``: two identical seed vehicles, 7 m between bogies of consecutive cars (8 axles)."""
        chk.one_of("Train.preset name", name, ("seed003",))
        v = Vehicle.preset("seed003")
        return cls(cars=(v, v), car_gap=7.0)

    @property
    def n_axles(self) -> int:
        """Number of axles (4 per car)."""
        return N_WHEELS * len(self.cars)

    @property
    def car_centres(self) -> np.ndarray:
        """Moving-frame x̃ of each car centre [m], shape (n_cars,)."""
        c = np.empty(len(self.cars))
        c[0] = -float(self.cars[0].axle_offsets[0])
        for i in range(1, len(self.cars)):
            prev, cur = self.cars[i - 1], self.cars[i]
            c[i] = c[i - 1] - 0.5 * prev.bogie_spacing - self.car_gap - 0.5 * cur.bogie_spacing
        return c

    @property
    def axle_positions(self) -> np.ndarray:
        """Moving-frame x̃_n of every axle, front to back [m], shape (n_axles,); x̃_0 = 0, others < 0.

        Seed train: 0, −2.2, −15, −17.2, −22, −24.2, −37, −39.2 m.
        """
        return np.concatenate([c + car.axle_offsets for c, car in zip(self.car_centres, self.cars)])

    @property
    def length(self) -> float:
        """Axle span, first to last axle [m] (39.2 m for the seed train)."""
        x = self.axle_positions
        return float(x[0] - x[-1])

    def static_wheel_loads(self, gravity: float = 9.81) -> np.ndarray:
        """Static wheel loads on one rail [N], shape (n_axles,), axle order."""
        return np.concatenate([car.static_wheel_loads(gravity) for car in self.cars])

    def _block_diagonal(self, omega, method: str) -> np.ndarray:
        w = _omega_array(omega)
        out = np.zeros(w.shape + (self.n_axles, self.n_axles), dtype=np.complex128)
        cache: dict[int, np.ndarray] = {}
        for i, car in enumerate(self.cars):
            key = id(car)
            if key not in cache:
                cache[key] = getattr(car, method)(w)
            s = slice(N_WHEELS * i, N_WHEELS * (i + 1))
            out[..., s, s] = cache[key]
        return out

    def receptance(self, omega) -> np.ndarray:
        """Vehicle receptance of the whole train on one rail, H_v (seed Eq. 2), block diagonal.

        Parameters
        ----------
        omega : array_like(float)
            Moving-frame angular frequency ω̃ [rad/s], any shape, nonzero (see :meth:`Vehicle.receptance`).

        Returns
        -------
        ndarray(complex), shape ``omega.shape + (n_axles, n_axles)``
            [m/N]; cars do not interact, so off-diagonal car blocks are zero.
        """
        return self._block_diagonal(omega, "receptance")

    def wheel_impedance(self, omega) -> np.ndarray:
        """Block-diagonal Z_v = H_v^{-1} of the train on one rail [N/m], shape ``omega.shape + (n_axles, n_axles)``;
        finite at ω̃ = 0 (see :meth:`Vehicle.wheel_impedance`)."""
        return self._block_diagonal(omega, "wheel_impedance")
