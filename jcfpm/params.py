"""Simulation parameters: names, defaults, units, allowed ranges, and their validation.

This table is the single source of truth: ``jcfpm simulate --param``, the Python API
and the workflow config all validate through :func:`validate_params`.  Defaults are
the thesis values (Table 4.4 with gamma = 1.45 of Table 4.5; loading of section
4.4.2) and Yade's scene (NOTES.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .io import InputError


@dataclass(frozen=True)
class Param:
    default: object
    kind: type
    unit: str
    description: str
    lo: float | None = None         # lower bound
    lo_open: bool = False           # True: value must be > lo, else >= lo
    hi: float | None = None         # upper bound
    hi_open: bool = False           # True: value must be < hi, else <= hi

    def range_text(self):
        if self.kind is bool:
            return "true or false"
        parts = []
        if self.lo is not None:
            parts.append(("> " if self.lo_open else "≥ ") + f"{self.lo:g}")
        if self.hi is not None:
            parts.append(("< " if self.hi_open else "≤ ") + f"{self.hi:g}")
        return " and ".join(parts) if parts else "any value"


PARAMS = {
    # material (radius-independent), thesis Table 4.4
    "young": Param(17e9, float, "Pa", "Young's modulus E of the particles", 0.0, True),
    "poisson": Param(0.15, float, "-", "Poisson's ratio nu (acts as ks/kn)", 0.0, True, 1.0, False),
    "density": Param(2400.0, float, "kg/m^3", "particle density rho", 0.0, True),
    "tensile_strength": Param(3.163e6, float, "Pa", "bond tensile strength t (eq. 3.10)", 0.0, False),
    "cohesion": Param(9e6, float, "Pa", "bond cohesion c (eq. 3.13)", 0.0, False),
    "friction_deg": Param(34.25, float, "deg", "local (bond) friction angle phi_b", 0.0, False, 90.0, True),
    "residual_friction_deg": Param(None, float, "deg",
                                   "residual friction angle phi_c after rupture (eq. 3.14); default = friction_deg",
                                   0.0, False, 90.0, True),
    "softening": Param(1.0, float, "-",
                       "tensile softening factor zeta (eq. 3.11): rupture opening / elastic-limit opening; 1 = Yade",
                       1.0, False),
    # model
    "gamma": Param(1.45, float, "-", "interaction range coefficient: bond if distance <= gamma (Ra+Rb)", 1.0, False, 3.0, False),
    "damping": Param(0.4, float, "-", "Cundall local non-viscous damping", 0.0, False, 1.0, True),
    "dt_safety": Param(0.8, float, "-", "time step = dt_safety * min R sqrt(rho/E)", 0.0, True, 2.0, False),
    "strain_rate": Param(0.5, float, "1/s", "axial strain rate (total platen speed / initial length)", 0.0, True, 1000.0, False),
    "stop_fraction": Param(0.5, float, "-", "stop once the stress falls below this fraction of the peak", 0.0, False, 1.0, True),
    "max_strain": Param(0.01, float, "-", "stop at this axial strain", 0.0, True, 0.5, False),
    "max_steps": Param(2_000_000, int, "-", "stop after this many steps", 1, False, 2_000_000_000, False),
    "record_every": Param(100, int, "steps", "history sampling interval", 1, False),
    "verlet_margin": Param(0.1, float, "R_min", "neighbour-list margin, in units of the smallest radius", 0.0, True, 10.0, False),
    "yade_compat": Param(False, bool, "-", "use Yade's stress area (approxSectionArea) and gauge length L0"),
    "threads": Param(0, int, "-", "numba threads (0 = all cores, or 1 below 5000 spheres)", 0, False, 1024, False),
}


def _coerce(name, p, value):
    if isinstance(value, str):
        s = value.strip()
        if p.kind is bool:
            low = s.lower()
            if low in ("1", "true", "yes", "on"):
                return True
            if low in ("0", "false", "no", "off"):
                return False
            raise InputError(f"{name} = {value!r}: must be true or false")
        try:
            x = float(s)
        except ValueError:
            raise InputError(f"{name} = {value!r}: not a number ({p.description} [{p.unit}])") from None
        if p.kind is int:
            if not x.is_integer():
                raise InputError(f"{name} = {s}: must be an integer")
            return int(x)
        return x
    if p.kind is bool:
        if isinstance(value, bool):
            return value
        raise InputError(f"{name} = {value!r}: must be true or false")
    if isinstance(value, bool):
        raise InputError(f"{name} = {value!r}: must be a number, not a boolean")
    if p.kind is int:
        if isinstance(value, float) and not value.is_integer():
            raise InputError(f"{name} = {value!r}: must be an integer")
        return int(value)
    return float(value)


def validate_params(values=None):
    """Return a complete, validated parameter dict (defaults filled in).

    Raises :class:`InputError` naming the key, the value and the allowed range,
    e.g. ``gamma = 0.8: interaction range coefficient ... must be ≥ 1``.
    """
    values = dict(values or {})
    unknown = sorted(set(values) - set(PARAMS))
    if unknown:
        raise InputError(f"unknown parameter(s) {', '.join(unknown)}; allowed: {', '.join(PARAMS)}")
    out = {}
    for name, p in PARAMS.items():
        v = values.get(name, p.default)
        if v is None:
            out[name] = None
            continue
        v = _coerce(name, p, v)
        if p.kind is not bool:
            if not math.isfinite(v):
                raise InputError(f"{name} = {v}: must be finite")
            bad = ((p.lo is not None and (v <= p.lo if p.lo_open else v < p.lo))
                   or (p.hi is not None and (v >= p.hi if p.hi_open else v > p.hi)))
            if bad:
                raise InputError(f"{name} = {v:g}: the {p.description} [{p.unit}] must be {p.range_text()}")
        out[name] = v
    if out["residual_friction_deg"] is None:
        out["residual_friction_deg"] = out["friction_deg"]
    return out


def parse_assignments(items):
    """Parse ``NAME=VALUE`` strings (CLI ``--param``) into a dict of strings."""
    out = {}
    for it in items or []:
        if "=" not in it:
            raise InputError(f"--param {it!r}: expected NAME=VALUE")
        k, v = it.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def json_schema():
    """JSON schema of the simulation parameters (the workflow's ``params`` section), generated
    from :data:`PARAMS` so that the workflow and the CLI share one set of ranges."""
    props = {}
    for name, p in PARAMS.items():
        if p.kind is bool:
            s = {"type": "boolean"}
        elif p.kind is int:
            s = {"type": "integer"}
        else:
            s = {"type": "number"} if p.default is not None else {"type": ["number", "null"]}
        if p.lo is not None:
            s["exclusiveMinimum" if p.lo_open else "minimum"] = p.lo
        if p.hi is not None:
            s["exclusiveMaximum" if p.hi_open else "maximum"] = p.hi
        s["default"] = p.default
        s["description"] = f"{p.description} [{p.unit}]"
        props[name] = s
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "description": "simulation parameters (generated from jcfpm.params.PARAMS; do not edit by hand)",
            "type": "object", "properties": props, "additionalProperties": False}


if __name__ == "__main__":
    import yaml

    print("# generated by: python -m jcfpm.params > workflow/schemas/params.schema.yaml (tests check it is current)")
    print(yaml.safe_dump(json_schema(), sort_keys=False, allow_unicode=True), end="")
