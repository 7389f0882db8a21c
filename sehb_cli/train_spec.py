"""The train specification: strict pydantic models of a train TOML file (a public contract).

A train file has a top-level ``[train]`` table (that is how ``sehb check`` tells it from a vehicle
spec), an array of ``[[vehicles]]`` in order from the front, and optional ``[requirements]``::

    [train]
    speed = "160 km/h"
    braking = "emergency"            # or "service" (the ED brake blends in service only)
    davis_a = "3 kN"                 # running resistance A + B v + C v^2
    gradient = -25                   # per mille, rising positive (a number, or a profile)
    adhesion = 0.15                  # or [[speed, adhesion], ...]

    [[vehicles]]
    name = "locomotive"
    mass = "84 t"
    ...
    [vehicles.conventional]          # the EN 14531-1 force chain, t_a and t_ab

    [[vehicles]]
    name = "car"
    count = 4
    sehb = "regional-car.toml"       # a sehb spec, relative to this file; its brake is simulated

Every value is a number in SI units or a string with units ("84 t", "160 km/h"); both are read
into SI floats. Gradients are in per mille and rising in the direction of travel positive, as on a
railway gradient board: a 25 per mille descent is -25 (the vehicle spec's ``requirements.slope``
is a down-gradient fraction, positive descending; a train is told the railway's way).
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, field_validator, model_validator

from sehb_cli.limits import MAX_SPEED
from sehb_cli.spec import Area, Force, Length, Mass, Pressure, Ratio, Speed, Time, _quantity

ResistanceB = Annotated[float, _quantity("N*s/m")]
ResistanceC = Annotated[float, _quantity("N*s**2/m**2")]

ADHESION_MAX = 0.5
"""Largest wheel-rail adhesion a train spec may state, [-] (dry rail reaches about 0.35; above 0.5
is no rail adhesion)."""
GRADIENT_MAX = 80.0
"""Steepest gradient of a profile, [per mille] (adhesion railways stay below about 70)."""


class Section(BaseModel):
    # defer_build: validated through TrainSpec, whose validator holds each section's schema (see
    # sehb_cli.spec.Section)
    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, defer_build=True)


KIND_NAMES = {"m/s": "speed", "m": "position", "N": "force"}
"""What the first column of a table holds, by its SI unit, for the messages."""


def _pairs(kind: str, value_name: str, low: float, high: float) -> Any:
    """A validator of a table ``[[x, y], ...]``: x a quantity of ``kind`` (ascending), y a number
    in [low, high]; a single number is a constant."""

    def parse(value: Any) -> Any:
        from sehb_cli.units import parse_quantity

        if isinstance(value, (int, float, str)) and not isinstance(value, bool):
            number = parse_quantity(value, "1") if isinstance(value, str) else float(value)
            points = [(0.0, number)]
        elif isinstance(value, (list, tuple)) and value:
            points = []
            for item in value:
                if not isinstance(item, (list, tuple)) or len(item) != 2:
                    raise ValueError(
                        f"{item!r}: expected a pair [{kind}, {value_name}] such as ['80 km/h', 0.3]"
                    )
                points.append((parse_quantity(item[0], kind), parse_quantity(item[1], "1")))
        else:
            raise ValueError(f"{value!r}: expected a number or a table [[{kind}, {value_name}], ...]")
        xs = [p[0] for p in points]
        if any(b <= a for a, b in zip(xs, xs[1:], strict=False)):
            column = KIND_NAMES.get(kind, kind)
            raise ValueError(f"{value!r}: the first column (a {column}) must rise from row to row")
        for _, y in points:
            if not (low <= y <= high) or not math.isfinite(y):
                raise ValueError(f"{y:g} is outside the plausible range [{low:g}, {high:g}] of {value_name}")
        return tuple(points)

    return BeforeValidator(parse)


def _force_table(value: Any) -> Any:
    """``[[speed, force], ...]`` in any units, ascending in speed; forces >= 0."""
    from sehb_cli.units import parse_quantity

    if not isinstance(value, (list, tuple)) or not value:
        raise ValueError(f"{value!r}: expected a table [[speed, force], ...] such as [['0 km/h', '0 kN']]")
    points = []
    for item in value:
        if not isinstance(item, (list, tuple)) or len(item) != 2:
            raise ValueError(f"{item!r}: expected a pair [speed, force] such as ['80 km/h', '60 kN']")
        v, f = parse_quantity(item[0], "m/s"), parse_quantity(item[1], "N")
        if not 0 <= f <= 2e6:
            raise ValueError(f"{f:g} N is outside the plausible range [0, 2e6] N of an ED brake force")
        points.append((v, f))
    if any(b[0] <= a[0] for a, b in zip(points, points[1:], strict=False)):
        raise ValueError(f"{value!r}: the speeds must rise from row to row")
    return tuple(points)


MuTable = Annotated[tuple[tuple[float, float], ...], _pairs("m/s", "mu", 0.05, 1.0)]
AdhesionTable = Annotated[tuple[tuple[float, float], ...], _pairs("m/s", "adhesion", 0.01, ADHESION_MAX)]
ForceTable = Annotated[tuple[tuple[float, float], ...], BeforeValidator(_force_table)]


class ConventionalBrake(Section):
    """``[vehicles.conventional]``: a pneumatic brake as EN 14531-1 calculates it, the force chain of
    cylinder, rigging and pads (or blocks) and a response of t_a and t_ab."""

    units: int = Field(ge=1, le=64, strict=True, description="Brake units (cylinders) of the vehicle [-]")
    cylinder_pressure: Pressure = Field(ge=1e4, le=2e6, description="Brake cylinder pressure p_C [Pa]")
    cylinder_area: Area = Field(ge=1e-4, le=0.5, description="Brake cylinder area A_C [m^2]")
    cylinder_ratio: Ratio = Field(default=1.0, gt=0, le=20, description="Cylinder transmission i_C [-]")
    cylinder_efficiency: Ratio = Field(default=1.0, gt=0.3, le=1, description="Cylinder efficiency eta_C [-]")
    cylinder_spring_force: Force = Field(
        default=0.0, ge=0, le=1e5, description="Return spring force of the cylinder, subtracted, F_s,C [N]"
    )
    rigging_ratio: Ratio = Field(default=1.0, gt=0, le=50, description="Rigging transmission i_rig [-]")
    rigging_efficiency: Ratio = Field(
        default=1.0, gt=0.3, le=1, description="Dynamic rigging efficiency eta_rig,dyn [-]"
    )
    rigging_spring_force: Force = Field(
        default=0.0, ge=0, le=1e5, description="Return spring force of the rigging, subtracted, F_s,rig [N]"
    )
    mu: MuTable = Field(
        description="Mean pad or block friction coefficient mu_m: a number, or [[speed, mu], ...] "
        "(linear between rows, held beyond them) [-]"
    )
    wheel_diameter: Length = Field(ge=0.3, le=1.5, description="Wheel diameter D [m]")
    friction_radius: Length | None = Field(
        default=None,
        ge=0.05,
        le=0.75,
        description="Effective friction radius r_S of a disc brake [m]; omitted: a tread brake, r_S = D / 2",
    )
    t_a: Time = Field(ge=0, le=20, description="Delay time of the cylinder pressure t_a [s]")
    t_ab: Time = Field(ge=0, le=60, description="Rise time of the cylinder pressure t_ab [s]")

    @model_validator(mode="after")
    def _radius_on_wheel(self) -> ConventionalBrake:
        if self.friction_radius is not None and self.friction_radius > self.wheel_diameter / 2:
            raise ValueError(
                f"friction_radius {self.friction_radius:g} m is larger than the wheel radius "
                f"{self.wheel_diameter / 2:g} m; expected r_S <= D / 2"
            )
        return self


class TrainVehicle(Section):
    """``[[vehicles]]``: one vehicle (or ``count`` identical ones) in order from the front."""

    name: str = Field(default="", max_length=60, description="Name in the report")
    count: int = Field(default=1, ge=1, le=40, strict=True, description="Identical vehicles in a row [-]")
    sehb: str | None = Field(
        default=None,
        description="A sehb vehicle spec (TOML, relative to the train file) whose brake is simulated",
    )
    conventional: ConventionalBrake | None = Field(default=None, description="A conventional brake")
    mass: Mass | None = Field(
        default=None,
        ge=1e3,
        le=3e5,
        description="Mass ready for service m_st [kg]; an sehb vehicle: its spec's",
    )
    rotating_mass: Mass | None = Field(
        default=None, ge=0, le=1e5, description="Equivalent rotating mass m_rot [kg]"
    )
    rotating_mass_share: Ratio | None = Field(
        default=None,
        ge=0,
        le=1,
        description="Rotating mass as a share of the mass, m_rot / m_st [-]; an sehb vehicle: its spec's "
        "rotary_inertia_factor - 1",
    )
    length: Length = Field(ge=2, le=50, description="Length over couplers [m]")
    axles: int = Field(
        ge=1, le=12, strict=True, description="Axles (all braked, sharing the mass equally) [-]"
    )
    mu_scatter: Ratio = Field(
        default=0.1,
        ge=0,
        le=0.3,
        description="Standard deviation of the friction coefficient as a fraction of its mean, for the "
        "Monte Carlo (default 0.1) [-]",
    )
    mass_scatter: Ratio = Field(
        default=0.05,
        ge=0,
        le=0.3,
        description="Standard deviation of the vehicle's mass (its load) over its mass, for the Monte "
        "Carlo (default 0.05) [-]",
    )
    response_scatter: Ratio = Field(
        default=0.08,
        ge=0,
        le=0.3,
        description="Standard deviation of the brake's response times (t_a and the build-up) over their "
        "nominal, for the Monte Carlo (default 0.08) [-]",
    )
    sensor_scatter: Ratio = Field(
        default=0.01,
        ge=0,
        le=0.1,
        description="SEHB: standard deviation of the measured supporting force over its reading (the "
        "pressure sensors' accuracy), for the Monte Carlo (default 0.01) [-]",
    )
    seal_scatter: Ratio = Field(
        default=0.5,
        ge=0,
        le=1,
        description="SEHB: standard deviation of the supporting cylinder's seal (Coulomb) friction over "
        "its spec value, for the Monte Carlo (default 0.5) [-]",
    )
    ed_brake: ForceTable | None = Field(
        default=None,
        description="Electrodynamic brake force available against speed, [[speed, force], ...] (service "
        "braking only; the friction brake supplies the rest of the demand)",
    )

    @model_validator(mode="after")
    def _one_brake(self) -> TrainVehicle:
        if (self.sehb is None) == (self.conventional is None):
            raise ValueError(
                "give exactly one brake: sehb = 'vehicle.toml' or a [vehicles.conventional] table"
            )
        if self.rotating_mass is not None and self.rotating_mass_share is not None:
            raise ValueError("give rotating_mass or rotating_mass_share, not both")
        if self.mass is not None and self.rotating_mass is not None and self.rotating_mass > self.mass:
            raise ValueError(
                f"rotating_mass: {self.rotating_mass:,.0f} kg is more than the mass {self.mass:,.0f} kg; "
                "expected at most the mass, as rotating_mass_share is at most 1"
            )
        if self.conventional is not None:
            if self.mass is None:
                raise ValueError("mass: missing (a conventional vehicle states its mass ready for service)")
            if self.rotating_mass is None and self.rotating_mass_share is None:
                raise ValueError(
                    "rotating_mass: missing (a conventional vehicle states rotating_mass or "
                    "rotating_mass_share)"
                )
        return self


class TrainSection(Section):
    """``[train]``: the train as a whole and the line it brakes on."""

    speed: Speed = Field(gt=1, le=MAX_SPEED, description="Speed at the brake command v0 [m/s]")
    braking: Literal["emergency", "service"] = Field(
        default="emergency", description="'emergency' (ED brake off) or 'service' (ED brake blended)"
    )
    davis_a: Force = Field(default=0.0, ge=0, le=1e5, description="Running resistance A [N] (default 0)")
    davis_b: ResistanceB = Field(
        default=0.0, ge=0, le=1e4, description="Running resistance B [N s/m] (default 0)"
    )
    davis_c: ResistanceC = Field(
        default=0.0, ge=0, le=1e3, description="Running resistance C [N s^2/m^2] (default 0)"
    )
    gradient: float | tuple[tuple[float, float], ...] = Field(
        default=0.0,
        description="Gradient in per mille, rising positive: a number, or a profile [[position, per "
        "mille], ...] each row holding from its position to the next (default 0, level)",
    )
    profile_end: Length | None = Field(
        default=None, description="End of the gradient profile [m] (required with a profile)"
    )
    start: Length = Field(default=0.0, description="Position of the train's front at the brake command [m]")
    adhesion: AdhesionTable = Field(
        default=((0.0, 0.15),),
        description="Available wheel-rail adhesion: a number or [[speed, adhesion], ...], at most 0.5 "
        "(default 0.15)",
    )
    mu_common: Ratio = Field(
        default=0.0,
        ge=0,
        le=1,
        description="Share of each vehicle's friction variance common to the whole train, for the "
        "Monte Carlo (default 0: independent) [-]",
    )
    adhesion_scatter: Ratio = Field(
        default=0.1,
        ge=0,
        le=0.3,
        description="Standard deviation of the available adhesion over its stated value, common to the "
        "whole train (one rail), for the Monte Carlo (default 0.1) [-]",
    )
    time_step: Time = Field(
        default=0.02, ge=1e-3, le=0.1, description="Step of the time integration (default 0.02 s) [s]"
    )

    @field_validator("gradient", mode="before")
    @classmethod
    def _gradient(cls, value: Any) -> Any:
        from sehb_cli.units import parse_quantity

        if isinstance(value, (int, float)) and not isinstance(value, bool):
            points = [(0.0, float(value))]
            constant = True
        elif isinstance(value, (list, tuple)) and value:
            points, constant = [], False
            for item in value:
                if not isinstance(item, (list, tuple)) or len(item) != 2:
                    raise ValueError(
                        f"{item!r}: expected a pair [position, per mille] such as ['1.2 km', -25]"
                    )
                points.append((parse_quantity(item[0], "m"), parse_quantity(item[1], "1")))
            xs = [p[0] for p in points]
            if any(b <= a for a, b in zip(xs, xs[1:], strict=False)):
                raise ValueError(f"{value!r}: the positions must rise from row to row")
        else:
            raise ValueError(f"{value!r}: expected a number (per mille) or [[position, per mille], ...]")
        for _, g in points:
            if not -GRADIENT_MAX <= g <= GRADIENT_MAX:
                raise ValueError(
                    f"{g:g} per mille is outside the plausible range [-{GRADIENT_MAX:g}, {GRADIENT_MAX:g}]"
                )
        return float(points[0][1]) if constant else tuple(points)

    @model_validator(mode="after")
    def _profile(self) -> TrainSection:
        if isinstance(self.gradient, tuple):
            if self.profile_end is None:
                raise ValueError("profile_end: missing (a gradient profile states where it ends)")
            if self.profile_end <= self.gradient[-1][0]:
                raise ValueError(
                    f"profile_end {self.profile_end:g} m: expected beyond the last row of the profile "
                    f"({self.gradient[-1][0]:g} m)"
                )
        return self


class TrainRequirements(Section):
    """``[requirements]`` of a train: what the train's brake must achieve (each optional)."""

    stopping_distance: Length | None = Field(
        default=None, ge=1, le=2e4, description="Longest stopping distance from speed (time-step method) [m]"
    )
    gradient: float | None = Field(
        default=None,
        ge=-GRADIENT_MAX,
        le=GRADIENT_MAX,
        description="Constant gradient the stopping distance is required on, per mille rising positive "
        "(default: the train's own line)",
    )
    max_adhesion_demand: Ratio | None = Field(
        default=None, gt=0, le=ADHESION_MAX, description="Largest adhesion any axle may demand [-]"
    )
    deceleration_min: Annotated[float, _quantity("m/s**2")] | None = Field(
        default=None, ge=0.05, le=5, description="Lowest equivalent deceleration a_e [m/s^2]"
    )
    deceleration_max: Annotated[float, _quantity("m/s**2")] | None = Field(
        default=None, ge=0.05, le=5, description="Highest equivalent deceleration a_e [m/s^2]"
    )

    @model_validator(mode="after")
    def _band(self) -> TrainRequirements:
        low, high = self.deceleration_min, self.deceleration_max
        if low is not None and high is not None and low >= high:
            raise ValueError(f"deceleration_min {low:g} m/s^2 is not below deceleration_max {high:g} m/s^2")
        return self


class TrainSpec(BaseModel):
    """A whole train file."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    train: TrainSection
    vehicles: list[TrainVehicle] = Field(description="The vehicles in order from the front")
    requirements: TrainRequirements = Field(default_factory=TrainRequirements)

    @field_validator("vehicles")
    @classmethod
    def _not_empty(cls, value: list[TrainVehicle]) -> list[TrainVehicle]:
        if not value:
            raise ValueError("empty train; expected at least one [[vehicles]] entry")
        return value


def _location(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in ("function-after[_parse(), float]",) or str(part).startswith(("function-", "tuple[")):
            continue
        else:
            out += ("." if out else "") + str(part)
    return out or "train"


def _model(parents: tuple[Any, ...]) -> Any:
    """The model of the table at ``parents`` ("vehicles", "conventional"), or None."""
    return {
        (): TrainSpec,
        ("train",): TrainSection,
        ("requirements",): TrainRequirements,
        ("vehicles",): TrainVehicle,
        ("vehicles", "conventional"): ConventionalBrake,
    }.get(tuple(parents))


def _out_of_range(loc: tuple[Any, ...], raw: dict[str, Any] | None, validated: Any) -> str | None:
    """A value outside its field's range, as the user wrote it and in SI, and the range in both
    ("'-100 km/h' (-27.78 m/s) is outside the plausible range > 1 and <= 100 m/s (> 3.6 and <= 360
    km/h)"), or None when the field is not a bounded quantity."""
    from sehb_cli.spec import annotation_unit, info_bounds, range_text
    from sehb_cli.units import written_unit

    model = _model(tuple(p for p in loc[:-1] if not isinstance(p, int)))
    info = model.model_fields.get(str(loc[-1])) if model is not None else None
    bounds = None if info is None else info_bounds(info)
    if info is None or bounds is None:
        return None
    low, low_in, high, high_in = bounds
    unit = annotation_unit(info.metadata, info.annotation) or "1"
    given: Any = raw
    for part in loc:
        given = given[part] if isinstance(given, (dict, list)) and _has(given, part) else None
    from sehb_cli.units import parse_quantity

    label = unit.replace("**", "^")
    try:
        value = parse_quantity(given, unit) if isinstance(given, str) else float(validated)
    except (ValueError, TypeError):
        return None
    si = f"{value:.4g} {label}" if unit != "1" else f"{value:.4g}"
    allowed = range_text((low, low_in, high, high_in), unit)
    written = written_unit(given, unit)
    if written is None or written[1] == 1.0:
        plain = f"{given!r} ({si})" if isinstance(given, str) else si
        shown = repr(given) if written is not None else plain
        return f"{shown} is outside the plausible range {allowed}"
    text, factor = written
    theirs = range_text(
        (None if low is None else low / factor, low_in, None if high is None else high / factor, high_in), "1"
    ).removesuffix(" [-]")
    return f"{given!r} ({si}) is outside the plausible range {theirs} {text} ({allowed})"


def _has(container: Any, part: Any) -> bool:
    if isinstance(container, dict):
        return part in container
    return isinstance(part, int) and 0 <= part < len(container)


BOUND_ERRORS = ("greater_than", "greater_than_equal", "less_than", "less_than_equal")


def _unknown(loc: tuple[Any, ...], path: str) -> str:
    """An unknown key: the fields its table takes, and the closest one."""
    import difflib

    parents = [p for p in loc[:-1] if not isinstance(p, int)]
    model: Any = _model(tuple(parents))
    if model is None:
        return f"{path}: unknown field"
    options = list(model.model_fields)
    close = difflib.get_close_matches(str(loc[-1]), options, n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    table = "the file" if not parents else "[" + ".".join(parents) + "]"
    return f"{path}: unknown field{hint}; {table} takes {', '.join(options)}"


def format_errors(exc: Any, raw: dict[str, Any] | None = None) -> list[str]:
    """One line per validation error: ``vehicles[2].mass: value: what is wrong and expected``; a
    value out of range as the user wrote it (``raw``, the file as read) and in SI, with the range."""
    import difflib

    lines = []
    errors = exc.errors(include_url=False)
    # a misspelt key shows as an unknown field and a missing one: say it once, at the misspelling
    unknown = [tuple(e["loc"]) for e in errors if e["type"] == "extra_forbidden"]
    suggested = {
        (*loc[:-1], close[0])
        for loc in unknown
        for close in [
            difflib.get_close_matches(
                str(loc[-1]),
                [
                    str(e["loc"][-1])
                    for e in errors
                    if e["type"] == "missing" and tuple(e["loc"][:-1]) == loc[:-1]
                ],
                n=1,
            )
        ]
        if close
    }
    for err in errors:
        loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and ("[" in p and "(" in p)))
        if err["type"] == "missing" and tuple(err["loc"]) in suggested:
            continue
        path = _location(loc)
        message = str(err["msg"]).removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            lines.append(_unknown(loc, path))
        elif err["type"] == "missing":
            lines.append(f"{path}: missing")
        elif err["type"] == "value_error":
            lines.append(f"{path}: {message}")
        elif err["type"] in BOUND_ERRORS and (text := _out_of_range(loc, raw, err.get("input"))):
            lines.append(f"{path}: {text}")
        else:
            given = repr(err.get("input"))
            given = given if len(given) <= 60 else given[:57] + "..."
            lines.append(f"{path}: {given}: {message[0].lower()}{message[1:]}")
    return lines


def is_train(raw: dict[str, Any]) -> bool:
    """Whether a parsed TOML document is a train file (a top-level [train] table)."""
    return isinstance(raw.get("train"), dict)


def validate(raw: dict[str, Any], source: str) -> TrainSpec:
    """Validate a parsed train file; every problem becomes one line of a SpecError."""
    from pydantic import ValidationError

    from sehb_cli.errors import SpecError

    if "vehicles" not in raw:
        raise SpecError(
            f"{source}: vehicles: empty train; expected at least one [[vehicles]] entry", source=source
        )
    try:
        return TrainSpec.model_validate(raw)
    except ValidationError as exc:
        lines = format_errors(exc, raw)
        first = exc.errors(include_url=False)[0]["loc"]
        raise SpecError(
            "\n".join(f"{source}: {line}" for line in lines),
            field=_location(tuple(first)) or None,
            source=source,
        ) from None


def load(path: Any) -> TrainSpec:
    """Read and validate a train file (TOML)."""
    from pathlib import Path

    from sehb_cli.io import read_toml

    raw = read_toml(Path(path))
    if not is_train(raw):
        from sehb_cli.errors import SpecError

        raise SpecError(
            f"{path}: [train]: missing; a train file has a top-level [train] table", source=str(path)
        )
    return validate(raw, str(path))
