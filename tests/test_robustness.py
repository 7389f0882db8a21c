"""Whatever a user writes, sizing ends in a result or a SehbError: never another exception."""

from __future__ import annotations

import tomllib

from hypothesis import given, settings
from hypothesis import strategies as st

from sehb_cli.errors import SehbError
from sehb_cli.io import BUILTIN, merge_with_defaults, prototype_text, validate
from sehb_cli.sizing import size

PROTOTYPE = tomllib.loads(prototype_text())
FIELDS = [(section, key) for section, table in PROTOTYPE.items() for key in table]

values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**6), max_value=10**6),
    st.booleans(),
    st.text(max_size=12),
    st.sampled_from(
        ["0 mm", "-5 bar", "1e300 m", "3 kg", "nan m", "inf N", "2 l/min", "0.5", "100 %", "", "auto"]
    ),
)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(FIELDS), values), min_size=1, max_size=4))
def test_random_field_values_never_escape_as_other_exceptions(changes):
    raw = {section: dict(table) for section, table in PROTOTYPE.items()}
    for (section, key), value in changes:
        raw[section][key] = value
    merged, _ = merge_with_defaults(raw, PROTOTYPE)
    try:
        size(validate(merged, BUILTIN))
    except SehbError:
        pass


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(FIELDS))
def test_every_field_can_be_left_out(field):
    section, key = field
    raw = {s: dict(t) for s, t in PROTOTYPE.items()}
    del raw[section][key]
    merged, _ = merge_with_defaults(raw, PROTOTYPE)
    try:
        size(validate(merged, BUILTIN))
    except SehbError:
        pass
