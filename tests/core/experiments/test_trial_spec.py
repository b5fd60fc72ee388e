"""TrialSpec's checks: every field refuses what is out of its bounds or of another type, and
the error names the field (the README promises it), whichever way the spec is made."""

import dataclasses
import math

import pytest

from sbot_core.experiments.trial_spec import SpecError, TrialSpec
from sbot_core.fields import field_type, settings


def bad_values(kind: type, meta) -> list:
    """Values the field must refuse: of another type, not finite, beyond each bound."""
    if kind is bool:
        return ['yes', 1, None]
    if kind is str:
        return ['no such value', 3, None]
    values = ['ten', None, True]
    if kind is float:
        values += [math.nan, math.inf, -math.inf]
    else:
        values += [1.5]
    if meta.low is not None:
        values.append(meta.low if meta.low_open else meta.low - 1)
    if meta.high is not None:
        values.append(meta.high if meta.high_open else meta.high * 2 + 1)
    return values


CASES = [(f.name, value) for f, meta in settings(TrialSpec)
         for value in bad_values(field_type(f), meta)]


@pytest.mark.parametrize('name, value', CASES, ids=[f'{n}={v!r}' for n, v in CASES])
def test_each_refused_value_is_named_by_its_field(name, value):
    with pytest.raises(SpecError) as refused:
        TrialSpec(**{name: value})
    assert str(refused.value).startswith(name), str(refused.value)
    with pytest.raises(SpecError) as refused:       # from a configuration file's mapping
        TrialSpec.from_dict({name: value}, where='trial.yaml')
    assert str(refused.value).startswith(f'trial.yaml: {name}'), str(refused.value)


def test_every_field_is_checked():
    """Each field has at least one value it refuses (none escapes the checks)."""
    assert {name for name, _ in CASES} == {f.name for f in dataclasses.fields(TrialSpec)}


@pytest.mark.parametrize('changes, text', [
    (dict(robots=500, duration=100_000.0), 'robots x steps'),
    (dict(prey_distance=0.3), 'prey_distance'),             # inside the start area
])
def test_fields_that_do_not_fit_together_are_named(changes, text):
    with pytest.raises(SpecError, match=text):
        TrialSpec(**changes)


def test_from_dict_names_unknown_fields_and_non_mappings():
    with pytest.raises(SpecError, match='unknown field.*robot_count'):
        TrialSpec.from_dict({'robot_count': 3})
    with pytest.raises(SpecError, match='expected a mapping'):
        TrialSpec.from_dict([1, 2])
    with pytest.raises(SpecError, match='field names must be text'):
        TrialSpec.from_dict({1: 2})


def test_valid_values_at_the_bounds_are_taken():
    spec = TrialSpec(robots=1, p_expl_to_chain=1.0, p_chain_to_expl=0.0, duration=0.1,
                     real_time_factor=0.01, seed=2 ** 63 - 1)
    assert (spec.robots, spec.steps, spec.seed) == (1, 1, 2 ** 63 - 1)
    assert TrialSpec.from_dict(spec.to_dict()) == spec
